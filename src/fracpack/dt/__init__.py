"""DT protocol: random sequential addition with a triangulation gap finder.

Disks are placed one at a time, largest first, each at a uniformly random
position among those where it overlaps nothing (random sequential addition,
RSA; docs/methods.md section 2). Box: the unit square, radii and positions in box
units. ``bc = "zero"``: every disk lies wholly inside the square;
``bc = "periodic"``: the unit torus.

How the gaps are found (the spec's "choice", kept exact):

* Every so often the placed centres are triangulated: a power (weighted
  Delaunay) triangulation by default, the plain Delaunay one as an option,
  with image disks beyond the walls (periodic: translated copies; zero BC:
  mirror images, which are never closer to an inside point than the wall)
  and four far corner points so that the square is covered.
* For each triangle T an upper bound g_T of max_{p in T} min_i(|p-c_i|-r_i)
  over its three vertex disks: the maximum lies on an edge, where it is at
  most (d_ij - r_i - r_j)/2, or at the interior point tangent to all three
  disks, which is solved for exactly; for zero BC also the largest wall
  distance in T.
* For the smallest radius rho of the coming batch, each triangle with
  g_T >= rho gets the exact bounding box of its free region (the part of T
  at least r_i + rho from each vertex centre).
* Disk k draws a triangle with g_T >= r_k with probability proportional to
  its box area and a uniform point in the box; it accepts the point if it
  lies in T and the disk there overlaps no placed disk (an exact test on a
  multi-level cell grid that holds every disk, including those placed since
  the last triangulation).

Because g_T and the boxes bound the admissible region from outside and every
box is sampled with the same density, accepted points are uniform over the
admissible region: the statistics are those of RSA. The triangulation is
rebuilt when the number of disks has grown by a fixed fraction (O(log N)
rebuilds, O(N log N) in all) or when the sampler keeps failing. That is
``sampler="boxes"``; the default, ``sampler="cells"``
(:mod:`~fracpack.dt.cell_sampler`), draws from the triangles' free-region polygons
and then from refined cells of the admissible region, whose emptiness it decides
exactly, and grows the triangulation by each batch's disks and their images
(:mod:`~fracpack.dt.triangulation`) instead of rebuilding it.

That is ``placement="uniform"``, the default. The study's own rule is
unpublished; ``placement="contact"`` is the other common reading of "put the
disk into a Delaunay gap": the disk touches two vertex disks of the drawn
triangle (sequential contact addition, as in geometric packing generators).
It makes contacts where RSA leaves gaps of order a between small disks,
which raises M(r) at r of a few a. It is not RSA: the statistics are those
of the rule.

The package: :mod:`~fracpack.dt.place` (the placement kernels and
:func:`~fracpack.dt.place.pack`), :mod:`~fracpack.dt.triangulation` (the triangulation of
the disks and their images: from scratch, or grown), :mod:`~fracpack.dt.highest` (the
target or the highest phi, :func:`~fracpack.dt.highest.pack_power_law`),
:mod:`~fracpack.dt.trim` (the boundary-trimmed construction). Its functions take plain
arguments; the stages build them from :class:`fracpack.settings.DTSettings`, where the
options' ranges are checked.
"""

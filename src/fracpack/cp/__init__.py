"""CP protocol: compression to a constant pressure in LAMMPS (docs/methods.md section 3).

A periodic start packing (a DT packing at phi ~ 0.66, or at 0.955 for DT+CP)
is scaled into LAMMPS units, compressed by a Berendsen barostat to the
target pressure p_a while frictionless, damped Hookean contacts relax it,
and read back onto the unit square.

Units
-----
LAMMPS runs in lj units with the normal stiffness kn = 1, the smallest radius
a = 1 and areal mass density 1, so that a disk of radius r has mass pi r^2
and the time unit is sqrt(1/kn) for unit mass. The start packing (unit
square, radii in box units) is multiplied by 1/a; the final box of edge L is
divided out again, so the stored packing is on the unit square like every
other. Pressures are in kn/a (2-d: force per length), energies in kn a^2,
times in LAMMPS units; ``dt_fraction`` is the timestep in units of the
collision time of the smallest disk, t_c = pi sqrt(m_min/kn) = pi**1.5.

Choices (not published, exposed here; see :class:`fracpack.settings.CPParams`)
------------------------------------------------------------
* Barostat. ``fix press/berendsen`` rescales the box each step by
  ``(1 - dt (p_a - P) / (pdamp * modulus))**(1/3)`` (LAMMPS uses the cube
  root in 2-d too), so only the product ``pdamp * modulus`` matters: while
  the disks are loose (P ~ 0) the edge shrinks at the rate
  d ln L / dt = p_a / (3 pdamp modulus). The default product 5 (time x kn/a)
  reaches p_a from phi 0.66 in about 1.4e5 steps at dt = t_c/25 (N = 2000,
  R/a = 21.5 to 100), the pressure overshooting p_a by at most 1-7% before
  settling. Measured at N = 2000, R/a = 21.5 (benchmarks/results/cp.md):
  products 1.25 / 5 / 20 give phi 0.9041 / 0.9053 / 0.9061 when P first
  reaches p_a, for 0.56 / 1.4 / 4.8 x 1e5 steps. The compression is affine
  and, at fixed product, faster than the response time of the largest disks
  (~ t_c R/a) at large R/a; raise the product with R/a for a more
  quasi-static compression.
* Timestep. ``dt_fraction`` <= 2 / (pi sqrt 12) ~ 0.184, the velocity-Verlet
  stability bound for the stiffest mode of a disk of mass m_min pressed by
  six contacts (omega**2 <= 12 kn / m_min by Gershgorin's theorem); 1/25 is
  the default (measured stable), 1/50 the check of its accuracy.
* Stop. Every ``check_every`` steps: |P/p_a - 1| < ``pressure_tol`` and the
  mean kinetic energy per disk below ``ke_threshold``, taken either over
  all disks (``stop_on = "all"``) or over disks that have a contact
  (``"contacts"``; rattlers hold most of the residual kinetic energy).
  After P reaches p_a, phi keeps creeping by ~1e-3 while the kinetic energy
  decays slowly (the default 1e-9 kn a^2 costs ~3 times the steps of 1e-8);
  the drift of phi over the last tenth of the run is stored with the
  packing. ``max_steps`` caps the run; reaching it is an error.
* Checks of the final state: all disks present, finite, masses pi r^2, and
  every overlap within its pair's bound: ``max_overlap`` (a) or
  ``max_overlap_load`` times p_a r / kn (r the pair's larger radius, at most half the
  smaller one), whichever is larger
  (:func:`fracpack.packing.overlap_bounds`); contacts at p_a overlap by about
  p_a r / kn, so giants overlap far more than small disks. And the stop by
  fracpack's own account (:func:`fracpack.cp.checks.check_stop`): the state read
  back has the last thermo row's step, phi and box, its pressure from the contacts
  is within ``pressure_tol`` (plus 0.01) of p_a and its kinetic energy per disk is
  below ``ke_threshold``; a LAMMPS (or ``$FRACPACK_LMP``) whose final state is not
  the one it reported is not accepted.
* Start: periodic, and the largest disk must stay below a quarter of the box
  up to phi = 1 (minimum image); at D = 1.5 this needs m >= 2.

Running LAMMPS
--------------
The LAMMPS console (``lmp`` of the PyPI ``lammps`` package) runs as a child
process, started directly with the environment its Python wrapper would set
(the mpich package's libmpi on LD_LIBRARY_PATH): in-process use needs libmpi
preloaded before Python starts, and a LAMMPS crash cannot take the Python
process down with it. It runs in a session of its own, killed whole (a launcher's
children too) when fracpack leaves by an exception, Ctrl-C or SIGTERM (one
sentence, exit status 1, resumable), or when the workflow that started fracpack
ends (a process of fracpack's process group above it, such as Snakemake and its
job's shell: a CP job killed with its workflow stops and resumes on the rerun;
``setsid`` or ``nohup`` detaches a run); when fracpack dies otherwise (SIGKILL, the OOM
killer), a guard process kills the session and the kernel sends LAMMPS SIGKILL
(prctl PR_SET_PDEATHSIG), so no LAMMPS outlives a killed ``fracpack pack cp``.
The work directory is fracpack's own (:mod:`fracpack.cp.workdir`): new, empty or
marked by an earlier run, locked while a run holds it, and only the files a run
writes are ever removed there.
``$FRACPACK_LMP`` overrides the
executable (e.g. a cluster build). ``ranks`` > 1 runs it under
``mpiexec -n ranks`` (the mpich package's), or under ``launcher``.
One rank and one thread is the default; every setting is bitwise
reproducible on the same machine, but OpenMP threads and MPI ranks change
the order of force sums, hence the trajectory (measured: 178000 / 195000 /
183000 steps for 2 threads / 2 ranks / serial on the same start). On 2
shared cores two OpenMP threads ran a 120-disk run 400 times slower than one
(spin-waiting); use them only on dedicated cores and large N.

Resuming
--------
Every ``restart_every`` steps LAMMPS writes a restart file
``restart.<step>`` into the run directory; fracpack records its SHA-256 beside it
as soon as it is complete (LAMMPS ends a complete file with its magic string),
the two newest are kept, and ``run.sha256`` records which input and start packing
they belong to. A run started again in the same directory with the same input and
start resumes from the newest complete restart file whose content still has its
checksum (a cut-short, damaged or unreadable one is set aside for the previous
one), truncates the thermo table to the rows before that step, and continues to
the same stop criterion (``run ... upto``); the packing records
``cp_resumed_from_step``. A damaged thermo table or fingerprint is set aside
(``<name>.unreadable``) and the run starts again from step 0, with a sentence.
A finished run deletes its restart files and keeps its final dump and thermo table
with their checksums (``finished.json``): the same run again (after Snakemake
removed the outputs of an interrupted workflow) takes them without running LAMMPS.
Writing restart files changes the trajectory at rounding level, and so does
a resume (the neighbour lists are rebuilt): measured on one 300-disk start,
171000 steps to the stop (KE < 1e-8) without restart files and 215000 with
one every 5000 steps; the run length is chaotic at that level. The same
settings and interruptions give the same bits.
"""

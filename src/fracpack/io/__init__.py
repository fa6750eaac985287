"""Files: what fracpack reads and writes, and how.

* :mod:`fracpack.io.atomic`: atomic writes of an output set, output path safety;
* :mod:`fracpack.io.layouts`: the HDF5 layouts (packing.h5, curves.h5, pores.h5, ...),
  their writers and their one validating reader;
* :mod:`fracpack.io.gsd`: the GSD copy of a packing.

The Packing type and its checks live on the ground floor (:mod:`fracpack.packing`),
the exceptions in :mod:`fracpack.errors`.
"""

"""Building the blocks' FMUs from the current sources.

Each block declares how it is built beside its own code, in a module
``fmu_build.py`` in its folder (``<name>_src/<folder>/fmu_build.py``) whose
``BUILD`` is a :class:`~gimbal_build.python_fmu.FmuSpec` (a pythonfmu FMU)
or a :class:`~gimbal_build.native_fmu.NativeSpec` (a C FMU); a package's C
twin declares itself in its ``native/`` folder
(``<name>_src/<folder>/native/fmu_build.py``). The build finds the blocks by
that file, so adding a block touches only its own folder (and the scenario
system files that wire it).

Modules
-------
python_fmu  :class:`FmuSpec` and :func:`build_fmu`: a pythonfmu FMU from its script and packages
native_fmu  :class:`NativeSpec`, model descriptions, compilation and packaging of C FMUs
native_block :class:`NativeBlock`: a C block's FMU generated from its Python tables (c/: the FMI layer)
discovery   :func:`discover` the blocks' declarations, :func:`build_all` of them
blocks_md   docs/BLOCKS.md, the FMU interface of every discovered block

Nothing here imports the master (gimbal_cosim), which calls this package.
"""

#: The file name by which a folder declares a block (module-level ``BUILD``).
SPEC_MODULE = "fmu_build.py"

#: The folder of a package's C twin (its physics in C, its own ``fmu_build.py``); a
#: pythonfmu FMU leaves it out.
NATIVE_DIR = "native"

"""Other tools' formats and masters: SSP 1.0 archives (:mod:`.ssp`) and their
runs by ``fmpy.ssp`` (:mod:`.fmpy_ssp`), libcosim's OspSystemStructure.xml and
scenario files (:mod:`.osp`), and runs of the same system in libcosim through
libcosimpy (:mod:`.libcosim`); the FMI 2.0 types' values in those files
(:mod:`.types`)."""

__all__ = ["ssp", "fmpy_ssp", "osp", "libcosim", "types"]

"""Other tools' formats and masters: SSP 1.0 archives (:mod:`.ssp`, and running
them with ``fmpy.ssp``), libcosim's OspSystemStructure.xml, scenario files and
runs through libcosimpy (:mod:`.osp`)."""

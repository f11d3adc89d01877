# bridge: DEM <-> FEM calibration comparison reports (later issue). Nothing to build yet.

//! FMI 2.0 Co-Simulation export (fmi2*).

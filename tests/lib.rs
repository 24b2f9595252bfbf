//! Integration tests: the paper's claims, checked on the simulator.

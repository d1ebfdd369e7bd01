"""The simulated world as a process: the ground truth and its ledger of skill calls."""

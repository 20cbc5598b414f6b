"""Front ends over the closed loop: run, plan, report, bench, sweeps and the gym env."""

"""aerobot_fmu: Python routes to the aerobot FMUs and their SSP systems.

- `simulate_system(ssp, stop_time, step_size, master)`: an SSP system of target/ssp in
  the Gauss-Seidel loop, fmpy's master or libcosim, each with an initialization exchange;
- `Flight` (open loop, the caller's commands), `fly_targets` (the closed loop with a target
  sequence);
- `runner` (one flight per parameter set, the campaigns' engine), `campaigns` (Monte Carlo
  and sensitivity on Dask), `calibration` (fitting free lift, convection and drag to
  telemetry), `plots`;
- `input_signals`: a complete fmpy input array from start values and the columns given.
"""

from .flight import Flight
from .inputs import input_signals
from .masters import MASTERS, fly_targets, fmpy_simulate_ssp, simulate_system, target_at
from .system import experiment, read_system, step_size

__all__ = ["MASTERS", "Flight", "experiment", "fly_targets", "fmpy_simulate_ssp", "input_signals",
           "read_system", "simulate_system", "step_size", "target_at"]

"""Quarter-car co-simulation rig around the HydraulicDamper FMU.

Modules
-------
model            quarter car (eq. 16), base-excited SDOF, road inputs, harmonic-balance start state
damper_ref       independent Python damper formulas (reference only)
fmu_master       FMU2Slave/FMU3Slave coupling (RK stages evaluate the FMU's direct feedthrough output); open_fmu loads either FMI version
implicit         fixed-step couplings: linearly implicit Rosenbrock (FMU directional derivatives), ZOH, RK4
reference        scipy solve_ivp reference integrator (no FMU)
transmissibility steady-state harmonic response and transmissibility
bump             transient bump response
sweep            Dask-parallel frequency sweeps
figures          matplotlib figures of the paper's Results section
cli              ``python -m quartercar figures --out results/`` (and the subcommands below)
vehicle          full car (7 DOF) / half car parameters and equations, wheel inputs with wheelbase delay
vehicle_master   co-simulation of the full car with one damper FMU per corner
roads            ISO 8608 random roads, bump / pothole / ramp events, road CSVs
kpi              ride and road-holding KPIs, ISO 2631-1 W_k weighting
vehicle_study    vehicle cases, runs and Dask sweeps; vehicle_figures: their figures
vehicle_cli      subcommands fullcar, road, kpi, vehicle-figures
fmu_params       FMU parameters from the modelDescription; cli_support, locate, ssv, signals: CLI helpers
"""
from .damper_ref import DamperParams
from .model import QuarterCar, SDOF, Harmonic, Bump, FunctionInput, TableInput

__all__ = ["DamperParams", "QuarterCar", "SDOF", "Harmonic", "Bump", "FunctionInput", "TableInput"]
__version__ = "0.1.0"

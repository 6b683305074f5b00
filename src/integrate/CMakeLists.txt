# Sources of this stage are added to the whirl library here.
# Time integration of the full system (docs/method.md section 11): options, the cycle
# monitor and dispatch; the fixed-step RK4 driver; the ARKODE/CVODE drivers.
target_sources(whirl PRIVATE integrate.cpp rk4.cpp sundials.cpp)
# The sparse model's integration: IDA with a CSC Jacobian and KLU (docs/fe-models.md).
target_sources(whirl PRIVATE sparse_integrate.cpp)
target_sources(whirl PRIVATE simulate.cpp)  # the model-level reference run (lead)

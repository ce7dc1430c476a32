# The LP backends library is defined here (GLPK, CLP adapters and their registry).

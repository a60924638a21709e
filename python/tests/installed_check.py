"""Run by install_and_import.cmake: wri comes from the installed prefix argv[1] and sweeps argv[2]."""
import sys

import wri

assert wri.__file__.startswith(sys.argv[1]), wri.__file__
r = wri.sweep(sys.argv[2], [7.5e-5], wri.grid(5, 100, 20))
assert all(r.converged)
print("imported", wri.__file__)

"""Reference implementations ("baselines") and the comparison harness for varistiff.

Everything here uses plain floats and NumPy/SciPy/python-control/MuJoCo only; no ``varistiff``
import is needed. See ``benchmarks/README.md``.
"""

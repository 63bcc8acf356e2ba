"""Numba kernels of the beam–slider model: arrays in, arrays out, integer status codes.

``banded``: the operator ℍ and the pivot-free banded LU (NOTES §2, §4);
``hht``: the HHT-α step with the monolithic or staggered contact and slider (NOTES §4–5).
"""

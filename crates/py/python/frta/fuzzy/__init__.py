"""The fuzzy inference engine: fuzzylite's FLL and MATLAB's FIS files, or the paper's systems.

``Engine.eval(x)`` evaluates a NumPy array of points, shape ``(n, inputs)`` (or one point of
``inputs`` values), into ``(n, outputs)`` float64 values (or ``outputs`` values): with the
engine's own defuzzifiers, which for a file are the tool's (fuzzylite's resolution and
methods: the values pyfuzzylite gives for the same file). ``eval(x, exact=True)`` replaces
every sampled defuzzifier with its exact counterpart (the exact centroid). A point with a NaN
input gives NaN outputs, as fuzzylite; batches of 256 points and more run with the GIL
released. Bad files, shapes and values raise ``frta.FuzzyError`` (a ``ValueError``).

>>> from frta.fuzzy import presets
>>> e = presets.frta()
>>> e.input_names
['distance', 'affinity']
>>> round(float(e.eval([0.25, 1.0])[0]), 4)
0.8333
"""

from .._native import Engine, FuzzyError
from . import presets

__all__ = ["Engine", "FuzzyError", "presets"]

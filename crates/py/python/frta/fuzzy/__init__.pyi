from .._native import Engine as Engine, FuzzyError as FuzzyError
from . import presets as presets

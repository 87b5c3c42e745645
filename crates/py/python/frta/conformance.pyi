from typing import Any

from ._native import ConformanceError as ConformanceError

def check(allocator: Any, cases: int = 200, seed: int = 7) -> None: ...

# Type stubs of mdle.campaign (docstrings live in campaign.py).
import os
from typing import Any, Dict, Iterable, List, Optional, Sequence, Union

import pandas

import mdle

COLUMNS: List[str]

class Item:
    index: int
    line: int
    args: List[str]
    case: Optional[mdle.Case]
    def __init__(self, index: int, line: int, args: Sequence[str], case: Optional[mdle.Case] = ...) -> None: ...

def read_list(path: Union[str, os.PathLike[str]]) -> List[Item]: ...
def items_for(cases: Union[str, os.PathLike[str], Iterable[Any]]) -> List[Item]: ...
def run_item(item: Item, runs: int = ..., optimiser: Optional[str] = ..., certify: bool = ...,
             budget_ms: int = ..., planner: Optional[Dict[str, Any]] = ...) -> List[Dict[str, Any]]: ...
def run(cases: Union[str, os.PathLike[str], Iterable[Any]], client: Any = ..., runs: int = ...,
        progress: Optional[bool] = ..., optimiser: Optional[str] = ..., certify: bool = ...,
        budget_ms: int = ..., workers: Optional[int] = ..., **options: Any) -> pandas.DataFrame: ...
def main(argv: Optional[Sequence[str]] = ...) -> int: ...

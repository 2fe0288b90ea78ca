"""Type stubs of the coco package (the extension module coco._native)."""

import os
from typing import Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ProgramArg = Union[str, "os.PathLike[str]", "Program"]
PathArg = Union[str, "os.PathLike[str]"]
Strings = Union[str, Sequence[str], None]
Evidence = Union[Mapping[str, bool], Sequence[Tuple[str, bool]], None]

DEFAULT_MIN_SIGMA: float
MAX_CELLS: int

class CocoError(Exception):
    """A program, query or map has errors; ``diagnostics`` holds every problem found."""

    diagnostics: list[Diagnostic]

class Diagnostic:
    """One problem found in a program: where it is (1-based, end exclusive), what it is, how to fix it."""

    file: str
    code: str
    severity: str
    message: str
    line: int
    column: int
    end_line: int
    end_column: int
    help: Optional[str]
    notes: list[str]

def check(program: ProgramArg, /) -> list[Diagnostic]:
    """Every diagnostic of a program (text or path), errors and warnings, in source order."""

def query(
    program: ProgramArg,
    queries: Strings = None,
    evidence: Evidence = None,
    *,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
) -> dict[str, float]:
    """Exact probabilities of the queries at one point, as ``coco query`` prints them."""

def tile_rows(n_y: int, tile: int, tiles: int) -> Tuple[int, int]:
    """Rows ``[start, end)`` of tile ``tile`` of ``tiles`` (1-based, from the south) of ``n_y`` rows."""

def map_bbox(
    map: PathArg,
    *,
    map_config: Optional[PathArg] = None,
    sigma: Optional[Mapping[str, float]] = None,
    frame: Optional[str] = None,
    tag_property: Optional[str] = None,
    pixel_scale: Optional[Tuple[float, float]] = None,
    image_height: Optional[float] = None,
) -> Tuple[float, float, float, float]:
    """The map's extent in the metric frame landscapes use (the default grid's bbox)."""

def write_landscape(
    path: PathArg,
    values: npt.NDArray[np.float64],
    bbox: Tuple[float, float, float, float],
    title: str = "",
    query: str = "",
) -> None:
    """Writes a ``(n_y, n_x)`` landscape over ``bbox`` as .npy, .tif (GeoTIFF), .csv or .png."""

class Program:
    """A constitution compiled once for landscapes (``constitution/2`` required)."""

    def __init__(self, program: Union[str, "os.PathLike[str]"], /, *, query: Optional[str] = None) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def text(self) -> str: ...
    @property
    def query(self) -> str: ...
    @property
    def relations(self) -> list[str]: ...
    @property
    def warnings(self) -> list[Diagnostic]: ...
    def landscape(
        self,
        map: Union[PathArg, StarMap],
        grid: Optional[Tuple[int, int]] = (300, 300),
        bbox: Optional[Tuple[float, float, float, float]] = None,
        samples: int = 25,
        seed: int = 0,
        set: Strings = None,
        evidence: Evidence = None,
        *,
        query: Optional[str] = None,
        min_sigma: float = ...,
        tile: Optional[Tuple[int, int]] = None,
        force: bool = False,
        map_config: Optional[PathArg] = None,
        sigma: Optional[Mapping[str, float]] = None,
        frame: Optional[str] = None,
        tag_property: Optional[str] = None,
        pixel_scale: Optional[Tuple[float, float]] = None,
        image_height: Optional[float] = None,
    ) -> npt.NDArray[np.float64]:
        """P(query | x) over a grid of ``map``, shape ``(n_y, n_x)``, row 0 south; ``tile=(i, n)``
        gives only row band ``i`` of ``n``."""
    def answer(self, queries: Strings = None, evidence: Evidence = None) -> dict[str, float]:
        """``coco.query`` on this program."""

class Landscape:
    """A landscape kept with its program and StaR Map for incremental updates."""

    def __init__(
        self, program: "Program", star_map: "StarMap", min_sigma: float = DEFAULT_MIN_SIGMA
    ) -> None: ...
    @property
    def values(self) -> npt.NDArray[np.float64]:
        """P(query | x) per cell, shape ``(n_y, n_x)``, row 0 south."""
    def update(
        self,
        input: str,
        values: Union[
            str, float, Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]
        ],
    ) -> dict[str, Union[bool, int, float]]:
        """New values for ``input`` (``"velocity(z)", "normal(0.5, 0.1)"``; a probability; or
        ``"over(x, red)", (mean, variance)``), re-evaluating only what depends on it."""

class StarMap:
    """Per-cell statistics of the map relations over sampled copies of an uncertain map."""

    @staticmethod
    def sample(
        map: PathArg,
        program: Optional[ProgramArg] = None,
        grid: Optional[Tuple[int, int]] = (300, 300),
        bbox: Optional[Tuple[float, float, float, float]] = None,
        samples: int = 25,
        seed: int = 0,
        *,
        query: Optional[str] = None,
        force: bool = False,
        map_config: Optional[PathArg] = None,
        sigma: Optional[Mapping[str, float]] = None,
        frame: Optional[str] = None,
        tag_property: Optional[str] = None,
        pixel_scale: Optional[Tuple[float, float]] = None,
        image_height: Optional[float] = None,
    ) -> StarMap: ...
    @staticmethod
    def load(path: PathArg) -> StarMap: ...
    def save(self, path: PathArg) -> None: ...
    def resample(
        self,
        map: Optional[PathArg] = None,
        *,
        map_config: Optional[PathArg] = None,
        sigma: Optional[Mapping[str, float]] = None,
    ) -> StarMap: ...
    @property
    def resampled_tags(self) -> list[str]: ...
    @property
    def grid(self) -> Tuple[int, int]: ...
    @property
    def bbox(self) -> Tuple[float, float, float, float]: ...
    @property
    def samples(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def relations(self) -> list[str]: ...
    def layer(
        self, relation: str, tag: str
    ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...

"""Type stubs of the native module wlmap._wlmap (see the docstrings for details)."""

import os
import pathlib
from typing import Any, Literal, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
F64 = npt.NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]
Columns = dict[str, Any]

__version__: str
SHEAR_CONVENTION: str

class Survey:
    """A survey: grid, source bins with n(z), per-component σ_e, cosmology."""

    def __init__(
        self,
        nx: int,
        ny: int,
        pixel_arcmin: float,
        bins: Sequence[Mapping[str, Any]],
        sigma_e: float = 0.25,
        cosmology: Optional[Mapping[str, float]] = None,
    ) -> None: ...
    @staticmethod
    def single_plane(
        nx: int,
        ny: int,
        pixel_arcmin: float,
        z_source: float,
        n_gal_per_arcmin2: float,
        sigma_e: float = 0.25,
        cosmology: Optional[Mapping[str, float]] = None,
    ) -> Survey: ...
    @staticmethod
    def paper() -> Survey: ...
    def projected(self) -> Survey: ...
    @property
    def nx(self) -> int: ...
    @property
    def ny(self) -> int: ...
    @property
    def pixel_arcmin(self) -> float: ...
    @property
    def sigma_e(self) -> float: ...
    @property
    def n_bins(self) -> int: ...
    @property
    def bins(self) -> list[dict[str, Any]]: ...
    @property
    def cosmology(self) -> dict[str, float]: ...
    @property
    def pixel_noise_sigma(self) -> F64: ...

class Simulation:
    """A simulated cluster field."""

    @property
    def gamma1(self) -> F64: ...
    @property
    def gamma2(self) -> F64: ...
    @property
    def noise_sigma(self) -> F64: ...
    @property
    def kappa_true(self) -> F64: ...
    @property
    def survey(self) -> Survey: ...
    @property
    def field(self) -> int: ...
    @property
    def mass_msun_h(self) -> float: ...
    @property
    def redshift(self) -> float: ...
    @property
    def concentration(self) -> float: ...
    @property
    def r_vir(self) -> float: ...
    @property
    def position(self) -> tuple[float, float]: ...
    @property
    def seed(self) -> Optional[int]: ...
    @property
    def realisation(self) -> Optional[int]: ...

class Reconstruction:
    """A reconstructed map (κ or δ) with its support, planes, noise and diagnostics."""

    @property
    def map(self) -> F64: ...
    @property
    def support(self) -> Optional[npt.NDArray[np.bool_]]: ...
    @property
    def support_per_scale(self) -> Optional[npt.NDArray[np.bool_]]: ...
    @property
    def kappa_b(self) -> Optional[F64]: ...
    @property
    def quantity(self) -> Literal["kappa", "delta"]: ...
    @property
    def planes(self) -> F64: ...
    @property
    def noise_sigma(self) -> Optional[F64]: ...
    @property
    def diagnostics(self) -> dict[str, float]: ...
    @property
    def method(self) -> str: ...
    @property
    def parameters(self) -> dict[str, Any]: ...
    @property
    def pixel_arcmin(self) -> float: ...

class Plan:
    """A method bound to a survey; reusable, thread-safe."""

    def reconstruct(
        self,
        gamma1: ArrayLike,
        gamma2: ArrayLike,
        noise: Optional[Union[float, ArrayLike]] = None,
    ) -> Reconstruction: ...
    @property
    def map_noise_sigma(self) -> Optional[list[float]]: ...
    @property
    def method(self) -> str: ...
    @property
    def survey(self) -> Survey: ...

class Method:
    """A mass-mapping method with validated parameters."""

    def __init__(self, name: str, **params: Any) -> None: ...
    def plan(self, survey: Survey) -> Plan: ...
    @property
    def name(self) -> str: ...
    @property
    def dimensionality(self) -> Literal["2D", "3D"]: ...
    @property
    def parameters(self) -> dict[str, Any]: ...

class ShearData:
    """Shear data read from a file or binned from a catalogue."""

    @property
    def gamma1(self) -> F64: ...
    @property
    def gamma2(self) -> F64: ...
    @property
    def noise_sigma(self) -> F64: ...
    @property
    def counts(self) -> Optional[F64]: ...
    @property
    def survey(self) -> Survey: ...
    @property
    def header(self) -> dict[str, Union[int, float, str, bool]]: ...
    @property
    def summary(self) -> Optional[str]: ...

def methods() -> dict[str, dict[str, Any]]: ...
def detectors() -> dict[str, dict[str, Any]]: ...
def simulate(
    field: Optional[int] = None,
    mass: Optional[float] = None,
    redshift: Optional[float] = None,
    realisation: int = 0,
    seed: int = 20150101,
    noiseless: bool = False,
    projected: bool = False,
    concentration: Optional[float] = None,
    supersample: int = 1,
) -> Simulation: ...
def detect(reconstruction: Reconstruction, kind: str, **params: Any) -> Columns: ...
def clumpfind(
    array: ArrayLike,
    tlow: Optional[float] = None,
    delta: Optional[float] = None,
    *,
    levels: Optional[Sequence[float]] = None,
    min_pixels: Optional[int] = None,
    connectivity: Optional[int] = None,
    split: Optional[Literal["fof", "nearest-peak"]] = None,
    allow_edge: Optional[bool] = None,
    reject_thin: Optional[bool] = None,
    cupid: bool = False,
    valid: Optional[ArrayLike] = None,
) -> tuple[npt.NDArray[np.int32], Columns]: ...
def bin_catalogue(
    ra: Any,
    dec: Optional[ArrayLike] = None,
    e1: Optional[ArrayLike] = None,
    e2: Optional[ArrayLike] = None,
    weight: Optional[ArrayLike] = None,
    z: Optional[ArrayLike] = None,
    *,
    e1_sign: int,
    e2_sign: int,
    z_err: Optional[ArrayLike] = None,
    z_true: Optional[ArrayLike] = None,
    m: Optional[ArrayLike] = None,
    c1: Optional[ArrayLike] = None,
    c2: Optional[ArrayLike] = None,
    **keys: Any,
) -> ShearData: ...
def read_shear(path: PathLike) -> ShearData: ...
def write_shear(
    path: PathLike,
    gamma1: ArrayLike,
    gamma2: ArrayLike,
    survey: Survey,
    noise: Optional[Union[float, ArrayLike]] = None,
    header: Optional[Mapping[str, Union[int, float, str, bool]]] = None,
) -> None: ...
def write_map(
    path: PathLike,
    reconstruction: Reconstruction,
    header: Optional[Mapping[str, Union[int, float, str, bool]]] = None,
) -> None: ...
def read_map(path: PathLike) -> Reconstruction: ...
def study(
    config: Optional[Union[PathLike, Mapping[str, Any]]] = None,
    out: Optional[PathLike] = None,
    *,
    preset: Optional[str] = None,
    threads: Optional[int] = None,
    shard: Optional[Union[str, tuple[int, int]]] = None,
) -> dict[str, int]: ...
def merge(dirs: Union[PathLike, Sequence[PathLike]], out: Optional[PathLike] = None) -> pathlib.Path: ...
def report(dir: PathLike, out: Optional[PathLike] = None) -> list[pathlib.Path]: ...
def read_results(dir: PathLike) -> dict[str, Columns]: ...
def rust_reconstruct_seconds(
    plan: Plan,
    gamma1: ArrayLike,
    gamma2: ArrayLike,
    repeats: int,
    noise: Optional[Union[float, ArrayLike]] = None,
) -> list[float]: ...
def _panic_inside_guard() -> None: ...

# Typing of uvcodec's public API (the docstrings in __init__.py say what each does). Angles in degrees.
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

from ._errors import Code as Code, Error as Error

__version__: str
FORMAT_VERSION: str

@overload
def encode(vectors: npt.ArrayLike, *, max_error: Optional[float] = ..., quantizer: Literal["oct", "sf"] = ..., bits: int = ...,
           window_bits: Optional[int] = ..., mapping: bool = ..., precise: bool = ..., margin: Optional[float] = ...,
           keep_invalid: bool = ..., threads: int = ..., return_permutation: Literal[False] = ...) -> bytes: ...
@overload
def encode(vectors: npt.ArrayLike, *, max_error: Optional[float] = ..., quantizer: Literal["oct", "sf"] = ..., bits: int = ...,
           window_bits: Optional[int] = ..., mapping: bool = ..., precise: bool = ..., margin: Optional[float] = ...,
           keep_invalid: bool = ..., threads: int = ...,
           return_permutation: Literal[True]) -> Tuple[bytes, npt.NDArray[np.uint64]]: ...
def decode(data: Any, *, threads: int = ..., max_count: Optional[int] = ...) -> npt.NDArray[np.float32]: ...
def info(data: Any) -> Dict[str, Any]: ...
def file_order(data: Any, vectors: npt.ArrayLike, *, threads: int = ...) -> npt.NDArray[np.uint64]: ...
def encode_image(normals: npt.ArrayLike, *, mask: Optional[npt.ArrayLike] = ..., max_error: Optional[float] = ..., lossless: bool = ...,
                 threads: int = ..., space: Literal["tangent", "world", "unknown"] = ..., flip_y: bool = ..., color_encoded: bool = ...,
                 channels: Optional[Sequence[str]] = ..., layer: str = ..., part: int = ..., origin: Tuple[int, int] = ...,
                 display_window: Optional[Tuple[int, int, int, int]] = ..., metadata: Optional[Any] = ...,
                 tile: Optional[int] = ..., bits: int = ..., quantizer: Literal["oct", "sf"] = ...,
                 format_version: Optional[Literal["1.1", "1.2", "1.3", "1.4"]] = ...) -> bytes: ...
def decode_image(data: Any, *, floats: bool = ..., threads: int = ..., max_count: Optional[int] = ...) -> Tuple[npt.NDArray[Any], npt.NDArray[np.bool_]]: ...
@overload
def encode_cloud(positions: npt.ArrayLike, normals: npt.ArrayLike, *, attributes: Optional[Mapping[str, npt.ArrayLike]] = ...,
                 max_error: Optional[float] = ..., position_error: float = ..., keep_order: bool = ..., faces: Optional[Any] = ...,
                 comments: Optional[str] = ..., threads: int = ..., return_permutation: Literal[False] = ...) -> bytes: ...
@overload
def encode_cloud(positions: npt.ArrayLike, normals: npt.ArrayLike, *, attributes: Optional[Mapping[str, npt.ArrayLike]] = ...,
                 max_error: Optional[float] = ..., position_error: float = ..., keep_order: bool = ..., faces: Optional[Any] = ...,
                 comments: Optional[str] = ..., threads: int = ...,
                 return_permutation: Literal[True]) -> Tuple[bytes, npt.NDArray[np.uint64]]: ...
def decode_cloud(data: Any, *, threads: int = ..., max_count: Optional[int] = ...) -> Dict[str, Union[npt.NDArray[Any], List[npt.NDArray[np.uint32]]]]: ...

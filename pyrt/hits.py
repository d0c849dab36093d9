"""Query results: read-only mappings with attribute access, like Open3D's result dicts."""

from __future__ import annotations

from collections.abc import Iterator, Mapping

import numpy as np


class _Result(Mapping):
    __slots__ = ("_data",)

    def __init__(self, data: dict[str, np.ndarray]) -> None:
        for arr in data.values():
            arr.flags.writeable = False
        object.__setattr__(self, "_data", dict(data))

    def __getitem__(self, key: str) -> np.ndarray:
        try:
            return self._data[key]
        except KeyError:
            raise KeyError(self._missing(key)) from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __getattr__(self, key: str) -> np.ndarray:
        try:
            return self._data[key]
        except KeyError:
            raise AttributeError(self._missing(key)) from None

    def _missing(self, key: str) -> str:
        return f"{type(self).__name__} has no field {key!r}"

    def __setattr__(self, key, value):
        raise AttributeError(f"{type(self).__name__} is read-only")

    def __repr__(self) -> str:
        fields = ", ".join(f"{k}: {v.dtype}{list(v.shape)}" for k, v in self._data.items())
        return f"{type(self).__name__}({fields})"


class Hits(_Result):
    """Closest hits, every array with the rays' leading shape ``S``:

    - ``t_hit`` (S) float: the ray parameter (units of ``|d|``), ``inf`` on a miss;
    - ``hit`` (S) bool;
    - ``geometry_ids`` (S) int32, −1 on a miss;
    - ``primitive_ids`` (S) int32, −1 on a miss: a mesh's face index, else the part (box face
      0..5 for −x, +x, −y, +y, −z, +z; cylinder and cone 0 body, 1 base cap, 2 end cap; 0 for
      sphere, plane, disc, triangle);
    - ``primitive_uvs`` (S, 2): barycentric (u, v) on triangles (P = (1−u−v)A + uB + vC), the
      parametrisation documented per primitive otherwise; 0 on a miss;
    - ``primitive_normals`` (S, 3): unit, world space, geometric, outward, not flipped toward
      the ray; 0 on a miss;
    - ``front_face`` (S) bool: ``dot(d, n) < 0`` (False on a miss);
    - ``points`` (S, 3), with ``cast_rays(..., return_points=True)`` only: o + t·d in world
      space, computed in float64 from the rays as given, then in t's dtype; NaN on a miss.

    ``cast_rays(..., surface=False)`` computes only the first four (about twice as fast for the
    sphere); asking for the others then raises an error that says so.
    """

    __slots__ = ("_surface",)
    SURFACE_KEYS = ("primitive_uvs", "primitive_normals", "front_face")

    def __init__(self, data: dict[str, np.ndarray], surface: bool = True) -> None:
        super().__init__(data)
        object.__setattr__(self, "_surface", surface)

    def _missing(self, key: str) -> str:
        if key in self.SURFACE_KEYS and not self._surface:
            return (f"{key} was not computed: cast_rays(..., surface=False) returns t_hit, hit, "
                    "geometry_ids and primitive_ids only (use surface=True)")
        if key == "points":
            return "points was not computed: ask cast_rays(..., return_points=True)"
        return f"Hits has no field {key!r}"

    def with_points(self, points: np.ndarray) -> Hits:
        """The same hits with ``points`` added."""
        return Hits({**self._data, "points": points}, surface=self._surface)


class Intersections(_Result):
    """Every crossing, CSR: ray i's crossings are entries ``ray_splits[i]:ray_splits[i+1]``
    (``ray_splits`` int64 of length N+1, N = number of rays, the leading shape flattened),
    sorted by ``t_hit``; ``ray_ids`` (int64) repeats i for each; ``geometry_ids``,
    ``primitive_ids`` (int32) and ``primitive_normals`` (K, 3) as in :class:`Hits`."""

"""From a study's axes to per-trajectory parameter arrays.

A grid is the Cartesian product of the sweep axes (dimensions in spec
order, each axis's values ascending as :class:`~bevel_taichi.spec.Study`
resolves them), plus a ``direction`` axis when a continuation runs both ways. Trajectories are the
grid's points flattened in C order; :meth:`Grid.parameters` gives the
``(n, len(PARAM_NAMES))`` array the kernels read.

An omega *line* (:class:`Line`, from :meth:`Grid.lines`) is the set of grid
points that differ only in omega: one combination of the other axes' values
and, for a continuation run, one direction, in the order a sweep visits them.
Continuation runs the lines in parallel and the omega steps one after
another (each point starts from the previous point's final state);
:meth:`Grid.line_order` gives, for each omega step, the flat trajectory index
of every line. The analysis locates bifurcation points along lines, and the
checks, calibration targets and report name a line by :attr:`Line.key`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import PARAM_INDEX, PARAM_NAMES

__all__ = ["Grid", "Line", "auto_chunk"]


@dataclass(frozen=True)
class Line:
    """One omega line of a grid (see module docs)."""

    index: int                    # position in Grid.lines()
    rows: np.ndarray              # flat trajectory indices, in sweep order
    values: dict[str, float]      # the other axes' values
    direction: str | None = None  # "up" or "down" in a continuation run; None for independent points

    @property
    def key(self) -> dict:
        """What names the line in summaries, checks and targets: the other
        axes' values, and the direction of a continuation run."""
        return {**self.values, **({"direction": self.direction} if self.direction else {})}


@dataclass(frozen=True)
class Grid:
    axes: dict[str, np.ndarray]        # sweep axes in spec order, values ascending
    base: dict[str, float]             # every parameter's value off the axes
    directions: tuple[str, ...] = ()   # () for independent runs; ("up",), ("down",), ("up", "down")

    @classmethod
    def from_study(cls, study) -> "Grid":
        integ = study.integration
        directions: tuple[str, ...] = ()
        if integ.mode == "continuation":
            directions = ("up", "down") if integ.direction == "both" else (integ.direction,)
        return cls(dict(study.axes), dict(study.base_parameters), directions)

    @property
    def dims(self) -> tuple[str, ...]:
        """Dimension names of gridded results (without ``sample``)."""
        return tuple(self.axes) + (("direction",) if len(self.directions) > 1 else ())

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.axes.values()) + (
            (len(self.directions),) if len(self.directions) > 1 else ())

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    def coords(self) -> dict[str, np.ndarray]:
        out = {name: np.asarray(v, dtype=float) for name, v in self.axes.items()}
        if len(self.directions) > 1:
            out["direction"] = np.array(self.directions)
        return out

    def parameters(self) -> np.ndarray:
        """(size, n_params) float64: row i holds trajectory i's parameters."""
        table = np.tile(np.array([self.base[n] for n in PARAM_NAMES]), (self.size, 1))
        axis_shape = tuple(len(v) for v in self.axes.values())
        mesh = np.meshgrid(*self.axes.values(), indexing="ij") if self.axes else []
        reps = len(self.directions) if len(self.directions) > 1 else 1
        for name, values in zip(self.axes, mesh):
            flat = values.reshape(axis_shape).reshape(-1)
            table[:, PARAM_INDEX[name]] = np.repeat(flat, reps)
        return table

    def direction_of(self) -> np.ndarray:
        """Direction name of each flat trajectory ('' for independent runs)."""
        if not self.directions:
            return np.full(self.size, "")
        return np.resize(np.array(self.directions), self.size)

    def line_order(self) -> np.ndarray:
        """(n_omega, n_lines) flat indices: column j is one continuation line,
        row k its k-th point in the line's own direction (omega ascending for
        'up', descending for 'down'). The omega axis must be ascending (a
        resolved study's always is): the direction alone sets the path."""
        if "omega" not in self.axes:
            raise ValueError("continuation needs omega as a sweep axis")
        index = np.arange(self.size).reshape(self.shape)
        w = list(self.axes).index("omega")
        index = np.moveaxis(index, w, 0)                      # omega first
        if len(self.directions) > 1:
            up, down = index[..., 0], index[..., 1][::-1]
            lines = [up.reshape(len(index), -1), down.reshape(len(index), -1)]
            return np.concatenate(lines, axis=1)
        lines = index.reshape(len(index), -1)
        return lines[::-1] if self.directions == ("down",) else lines

    def lines(self) -> list[Line]:
        """The grid's omega lines (omega ascending for independent points)."""
        if "omega" not in self.axes:
            return []
        order = Grid(self.axes, self.base, self.directions or ("up",)).line_order().T
        params = self.parameters()
        direction = self.direction_of()
        others = [name for name in self.axes if name != "omega"]
        return [Line(j, rows, {k: float(params[rows[0], PARAM_INDEX[k]]) for k in others},
                     str(direction[rows[0]]) or None) for j, rows in enumerate(order)]

    @property
    def line_keys(self) -> list[str]:
        """The keys of :attr:`Line.key`: the other axes, and ``direction``
        when a continuation runs both ways (one direction names no line)."""
        return [k for k in self.axes if k != "omega"] + (["direction"] if len(self.directions) > 1 else [])

    def line_key_problem(self, key: str) -> str | None:
        """Why ``key`` cannot name a line as an extra key of an expected point
        or a calibration target (None: it names another sweep axis)."""
        others = [k for k in self.axes if k != "omega"]
        if key in others:
            return None
        return (f"'{key}' is not another sweep axis of the study "
                f"(line keys: {', '.join(others) or 'none, the study has one line'})")

    def slot_order(self) -> np.ndarray:
        """Storage order of trajectories in a chunked run: slot k holds flat
        trajectory ``slot_order()[k]``. Independent runs keep grid order;
        continuation runs store line after line, so that a chunk of whole
        lines is a contiguous range of slots."""
        if not self.directions:
            return np.arange(self.size)
        return self.line_order().T.reshape(-1)

    def chunks(self, size: int | None = None) -> list[tuple[int, int]]:
        """Contiguous slot ranges [a, b) of about ``size`` trajectories (whole
        lines for continuation). ``size`` None: automatic (see :func:`auto_chunk`)."""
        unit = self.line_order().shape[0] if self.directions else 1
        size = auto_chunk(self.size) if size is None else size
        step = max(unit, (size // unit) * unit)
        return [(a, min(a + step, self.size)) for a in range(0, self.size, step)]


def auto_chunk(n: int) -> int:
    """Trajectories per chunk: whole grids up to 4096 points, then chunks of
    4096-65536 (enough work per chunk to keep 2-16 threads busy, small enough
    that an interruption loses little)."""
    if n <= 4096:
        return n
    return int(min(65536, max(4096, n // 16)))

"""Checkpointable accumulators: :class:`Resumable` gives an observer
``state_dict()`` / ``load_state_dict()`` (the protocol of
:meth:`dem.Simulation.save_checkpoint` and :meth:`dem.Simulation.resume`)
from its attributes, so that a run resumed from a checkpoint with a fresh
accumulator ends with the same sums, bit for bit, as an uninterrupted run.

The state is plain numpy arrays (no pickle): every array or numpy scalar
attribute is one array, and a JSON ``skeleton`` holds the structure and the
Python scalars (floats are written with ``repr``, which round-trips).
Attributes named in the class's ``_CONFIG`` are the accumulator's settings:
they are not restored but must equal the saved ones (a fresh accumulator made
with other settings is refused, naming the setting).
"""
from __future__ import annotations

import json
from typing import Any, ClassVar

import numpy as np

__all__ = ["Resumable"]

_FORMAT = 1


class Resumable:
    """Mixin: ``state_dict()`` / ``load_state_dict()`` from ``vars(self)``."""

    _CONFIG: ClassVar[tuple] = ()          # settings compared, not restored
    _NESTED: ClassVar[dict] = {}           # classes allowed inside the state, by name

    def state_dict(self) -> dict:
        """The accumulator's whole state as numpy arrays (for checkpoints)."""
        arrays: dict[str, np.ndarray] = {}
        skeleton = {"format": _FORMAT, "class": type(self).__qualname__,
                    "attrs": {k: _encode(v, arrays, self._NESTED) for k, v in vars(self).items()}}
        return {"skeleton": np.array(json.dumps(skeleton, allow_nan=True)), **arrays}

    def load_state_dict(self, state) -> None:
        """Take back a :meth:`state_dict` (from :meth:`dem.Simulation.resume`).
        The accumulator must have been made with the same settings; another
        class, another setting or an incomplete state raises ``ValueError``."""
        name = type(self).__qualname__
        if not isinstance(state, dict) or "skeleton" not in state:
            raise ValueError(f"{name} state lacks its 'skeleton' (not a {name}.state_dict())")
        try:
            skeleton = json.loads(str(np.asarray(state["skeleton"])[()]))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{name} state: unreadable skeleton ({exc})") from None
        if not isinstance(skeleton, dict) or skeleton.get("format") != _FORMAT \
                or not isinstance(skeleton.get("attrs"), dict):
            raise ValueError(f"{name} state: the skeleton is not a format-{_FORMAT} state")
        if skeleton.get("class") != name:
            raise ValueError(f"the state is of a {skeleton.get('class')}, not of a {name}")
        saved = skeleton["attrs"]
        missing = sorted(set(vars(self)) - set(saved))
        if missing:
            raise ValueError(f"{name} state lacks {missing}")
        arrays = {k: np.asarray(v) for k, v in state.items() if k != "skeleton"}
        mine: dict[str, np.ndarray] = {}
        for key in self._CONFIG:
            here = _encode(getattr(self, key), mine, self._NESTED)
            there = _decode(saved[key], arrays, self._NESTED)
            if not _same(_decode(here, mine, self._NESTED), there):
                raise ValueError(f"{name}: {key} = {_short(getattr(self, key))} differs from "
                                 f"the saved accumulator's {_short(there)}")
        restored = {k: _decode(v, arrays, self._NESTED) for k, v in saved.items()
                    if k not in self._CONFIG}
        for k, v in restored.items():
            setattr(self, k, v)


def _short(v: Any) -> str:
    return f"{v!r:.80}"


def _encode(v: Any, arrays: dict, nested: dict) -> Any:
    if isinstance(v, (np.ndarray, np.generic)):
        key = f"a{len(arrays)}"
        arrays[key] = np.array(v)
        return {"$a" if isinstance(v, np.ndarray) else "$s": key}
    if v is None or isinstance(v, (bool, int, float, str)):
        return v
    if isinstance(v, (list, tuple)):
        return {"$l" if isinstance(v, list) else "$t": [_encode(x, arrays, nested) for x in v]}
    if isinstance(v, dict):
        return {"$d": [[_encode(k, arrays, nested), _encode(x, arrays, nested)]
                       for k, x in v.items()]}
    cls = type(v)
    if nested.get(cls.__qualname__) is cls:
        fields = getattr(v, "__dataclass_fields__", None)
        items = ({f: getattr(v, f) for f in fields} if fields is not None else vars(v))
        return {"$o": cls.__qualname__, "f": {k: _encode(x, arrays, nested)
                                              for k, x in items.items()}}
    raise TypeError(f"cannot checkpoint a {cls.__name__} attribute")


def _decode(v: Any, arrays: dict, nested: dict) -> Any:
    if not isinstance(v, dict):
        return v
    if "$a" in v or "$s" in v:
        key = v.get("$a", v.get("$s"))
        if key not in arrays:
            raise ValueError(f"the state lacks the array {key!r}")
        a = np.array(arrays[key])
        return a if "$a" in v else a[()]
    if "$l" in v:
        return [_decode(x, arrays, nested) for x in v["$l"]]
    if "$t" in v:
        return tuple(_decode(x, arrays, nested) for x in v["$t"])
    if "$d" in v:
        return {_decode(k, arrays, nested): _decode(x, arrays, nested) for k, x in v["$d"]}
    if "$o" in v:
        cls = nested.get(v["$o"])
        if cls is None:
            raise ValueError(f"the state holds an unknown object {v['$o']!r}")
        fields = {k: _decode(x, arrays, nested) for k, x in v["f"].items()}
        if hasattr(cls, "__dataclass_fields__"):
            return cls(**fields)
        obj = cls.__new__(cls)
        obj.__dict__.update(fields)
        return obj
    raise ValueError(f"unreadable state entry {v!r:.60}")


def _same(a: Any, b: Any) -> bool:
    if isinstance(a, (np.ndarray, np.generic)) or isinstance(b, (np.ndarray, np.generic)):
        a, b = np.asarray(a), np.asarray(b)
        return a.shape == b.shape and bool(np.array_equal(a, b, equal_nan=a.dtype.kind == "f"))
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(map(_same, a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_same(a[k], b[k]) for k in a)
    if hasattr(a, "__dataclass_fields__") and type(a) is type(b):
        return all(_same(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__)
    if isinstance(a, float) and isinstance(b, float) and a != a and b != b:
        return True
    return type(a) is type(b) and a == b

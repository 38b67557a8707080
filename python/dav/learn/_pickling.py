"""Pickling for estimators that hold a Rust core object in ``self._core``."""

from __future__ import annotations


class PicklesCore:
    """Pickles ``self._core`` as the bytes of its own encoding (``to_bytes``/``from_bytes``)."""

    _core_class: type

    def __getstate__(self):
        state = self.__dict__.copy()
        core = state.pop("_core", None)
        if core is not None:
            state["_core_bytes"] = core.to_bytes()
        return state

    def __setstate__(self, state):
        payload = state.pop("_core_bytes", None)
        self.__dict__.update(state)
        if payload is not None:
            self._core = self._core_class.from_bytes(payload)

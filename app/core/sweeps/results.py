"""The result table of a sweep: columns (numpy arrays), rows, CSV, Parquet, summary."""

from __future__ import annotations

import io
import math
from pathlib import Path
from typing import Any

import numpy as np

from app.core.sweeps.analyses import BOOL


class Table:
    """``n`` rows: ``index``, the inputs (user paths), the outputs, ``error``; ``done`` marks
    the rows computed so far.  Boolean outputs are stored as int8 (-1 = missing)."""

    def __init__(self, inputs: dict[str, np.ndarray], outputs: dict[str, str], n: int):
        self.n = n
        self.inputs = inputs
        self.kinds = dict(outputs)
        self.outputs: dict[str, np.ndarray] = {
            k: (np.full(n, -1, dtype=np.int8) if kind == BOOL else np.full(n, np.nan))
            for k, kind in outputs.items()
        }
        self.error = np.full(n, None, dtype=object)
        self.done = np.zeros(n, dtype=bool)

    # ------------------------------------------------------------------ filling
    def set_value(self, i: int, name: str, value: Any) -> None:
        col = self.outputs.get(name)
        if col is None:
            return
        if value is None:
            return
        col[i] = (1 if value else 0) if self.kinds[name] == BOOL else float(value)

    def add_error(self, i: int, msg: str | None) -> None:
        if msg:
            self.error[i] = msg if self.error[i] is None else f"{self.error[i]}; {msg}"

    @property
    def n_done(self) -> int:
        return int(self.done.sum())

    def columns(self) -> list[str]:
        return ["index", *self.inputs, *self.outputs, "error"]

    # ------------------------------------------------------------------ reading
    def _value(self, name: str, i: int):
        if name in self.outputs:
            v = self.outputs[name][i]
            if self.kinds[name] == BOOL:
                return None if v < 0 else bool(v)
            return None if not math.isfinite(v) else float(v)
        v = self.inputs[name][i]
        return v.item() if isinstance(v, np.generic) else v

    def rows(
        self, *, offset: int = 0, limit: int | None = None, done_only: bool = True
    ) -> list[dict]:
        idx = np.flatnonzero(self.done) if done_only else np.arange(self.n)
        idx = idx[offset : None if limit is None else offset + limit]
        names = [*self.inputs, *self.outputs]
        return [
            {"index": int(i), **{k: self._value(k, i) for k in names}, "error": self.error[i]}
            for i in idx
        ]

    def arrow(self, *, done_only: bool = True):
        import pyarrow as pa

        sel = np.flatnonzero(self.done) if done_only else np.arange(self.n)
        cols: dict[str, Any] = {"index": pa.array(sel.astype(np.int64))}
        for k, v in self.inputs.items():
            vv = v[sel]
            cols[k] = pa.array(vv.tolist() if vv.dtype == object else vv)
        for k, v in self.outputs.items():
            vv = v[sel]
            if self.kinds[k] == BOOL:
                cols[k] = pa.array(vv == 1, mask=vv < 0)
            else:
                cols[k] = pa.array(vv, mask=~np.isfinite(vv))
        cols["error"] = pa.array(self.error[sel].tolist(), type=pa.string())
        return pa.table(cols)

    def to_parquet(self, path_or_buf) -> None:
        import pyarrow.parquet as pq

        pq.write_table(self.arrow(), path_or_buf)

    def parquet_bytes(self) -> bytes:
        buf = io.BytesIO()
        self.to_parquet(buf)
        return buf.getvalue()

    def csv_bytes(self) -> bytes:
        import pyarrow.csv as pcsv

        buf = io.BytesIO()
        pcsv.write_csv(self.arrow(), buf)
        return buf.getvalue()

    @classmethod
    def from_parquet(cls, path: Path, inputs: list[str], outputs: dict[str, str], n: int) -> Table:
        import pyarrow.parquet as pq

        t = pq.read_table(path)
        idx = t.column("index").to_numpy()
        cols_in = {}
        for k in inputs:
            vals = t.column(k).to_pylist()
            arr = np.asarray(vals)
            if arr.dtype.kind not in "fiub":
                arr = np.asarray(vals, dtype=object)
            full = np.empty(n, dtype=arr.dtype if arr.dtype != object else object)
            if full.dtype.kind == "f":
                full[:] = np.nan
            full[idx] = arr
            cols_in[k] = full
        table = cls(cols_in, outputs, n)
        for k, kind in outputs.items():
            if k not in t.column_names:
                continue
            col = t.column(k)
            if kind == BOOL:
                vals = np.array(
                    [-1 if v is None else int(v) for v in col.to_pylist()], dtype=np.int8
                )
            else:
                vals = col.cast("float64").fill_null(float("nan")).to_numpy()
            table.outputs[k][idx] = vals
        for i, e in zip(idx, t.column("error").to_pylist(), strict=True):
            table.error[int(i)] = e
        table.done[idx] = True
        return table

    # ------------------------------------------------------------------ summary
    def summary(self) -> dict[str, dict]:
        """Per numeric column of the done rows: count, min, max, mean, std; per boolean
        output: count and the fraction true; ``errors``: rows with an error."""
        sel = self.done
        out: dict[str, dict] = {}
        for k, v in {**self.inputs, **self.outputs}.items():
            vv = v[sel]
            if k in self.kinds and self.kinds[k] == BOOL:
                have = vv >= 0
                out[k] = {
                    "count": int(have.sum()),
                    "true_fraction": float((vv[have] == 1).mean()) if have.any() else None,
                }
            elif vv.dtype.kind in "fiu":
                vv = vv.astype(float)
                f = vv[np.isfinite(vv)]
                out[k] = {
                    "count": int(f.size),
                    **(
                        {
                            "min": float(f.min()),
                            "max": float(f.max()),
                            "mean": float(f.mean()),
                            "std": float(f.std()),
                        }
                        if f.size
                        else {}
                    ),
                }
        out["errors"] = {"count": int(sum(1 for e in self.error[sel] if e))}
        return out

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

    def arrow(self, *, done_only: bool = True, rows: np.ndarray | None = None):
        """The rows as a pyarrow table: the done rows (``done_only``), all rows, or the rows
        ``rows`` (indices, e.g. a chunk just finished)."""
        import pyarrow as pa

        if rows is not None:
            sel = np.asarray(rows, dtype=np.int64)
        else:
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

    def to_parquet(self, path_or_buf, *, rows: np.ndarray | None = None) -> None:
        """The done rows (or the rows ``rows``) as a Parquet file."""
        import pyarrow.parquet as pq

        pq.write_table(self.arrow(rows=rows), path_or_buf)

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
    def from_parquet(
        cls, path: Path | list[Path], inputs: list[str], outputs: dict[str, str], n: int
    ) -> Table:
        """The table of one Parquet file, or of several (the parts of a job written chunk by
        chunk: read back as one table; a row in two parts takes the later part's values)."""
        import pyarrow.parquet as pq

        paths = [path] if isinstance(path, (str, Path)) else list(path)
        parts = [pq.read_table(p) for p in paths]
        idx = (
            np.concatenate([t.column("index").to_numpy() for t in parts]).astype(np.int64)
            if parts
            else np.zeros(0, dtype=np.int64)
        )
        cols_in = {}
        for k in inputs:
            vals = [v for t in parts for v in t.column(k).to_pylist()]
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
            chunks = []
            for t in parts:
                m = t.num_rows
                if k not in t.column_names:
                    chunks.append(np.full(m, -1 if kind == BOOL else np.nan))
                    continue
                col = t.column(k)
                if kind == BOOL:
                    chunks.append(np.array([-1 if v is None else int(v) for v in col.to_pylist()]))
                else:
                    chunks.append(col.cast("float64").fill_null(float("nan")).to_numpy())
            if chunks:
                vals = np.concatenate(chunks)
                table.outputs[k][idx] = vals.astype(table.outputs[k].dtype)
        errors = [e for t in parts for e in t.column("error").to_pylist()]
        for i, e in zip(idx, errors, strict=True):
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

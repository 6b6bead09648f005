"""The write path's statements, compiled once and run on the driver's own cursor.

SQLAlchemy's work around each execution (the statement's cache key, parameter processing,
the execution context and result set-up) cost 35-45 µs a statement on SQLite, ten times
what SQLite itself spent; the writer thread runs three of them per save with the GIL held,
which the event loop needs. A :class:`Prepared` statement is the same Core statement,
compiled by SQLAlchemy once per dialect and set of parameters, with the columns' own bind
and result processors (a date-time is written and read exactly as SQLAlchemy does): only
the cursor call remains. It runs inside the connection's transaction and savepoints, which
are the driver connection's. Drivers with named parameters (PostgreSQL's) keep SQLAlchemy's
execution: the writer thread, and so the cost, is SQLite's.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any, NamedTuple

import sqlalchemy as sa
from sqlalchemy.engine import Dialect


class _Compiled(NamedTuple):
    sql: str
    binds: tuple[tuple[str, Callable[[Any], Any] | None], ...]  # positional: name, processor
    results: tuple[Callable[[Any], Any] | None, ...]
    row: type | None  # a named tuple of the selected columns


class Prepared:
    """``statement`` run with a dict of parameters; ``rowcount`` or ``one_or_none``."""

    def __init__(self, statement: sa.Executable) -> None:
        self.statement = statement
        self._compiled: dict[tuple[type, str, frozenset[str]], _Compiled] = {}

    def rowcount(self, conn: sa.Connection, params: Mapping[str, Any]) -> int:
        """Run a DML statement; how many rows it changed."""
        if not conn.dialect.positional:
            return conn.execute(self.statement, params).rowcount
        cursor = self._run(conn, params)
        try:
            return cursor.rowcount
        finally:
            cursor.close()

    def one_or_none(self, conn: sa.Connection, params: Mapping[str, Any]) -> Any:
        """Run a SELECT; its one row (columns as attributes) or None."""
        if not conn.dialect.positional:
            return conn.execute(self.statement, params).one_or_none()
        compiled = self._compile(conn.dialect, params)
        cursor = self._run(conn, params, compiled)
        try:
            rows = cursor.fetchmany(2)
        finally:
            cursor.close()
        if not rows:
            return None
        if len(rows) > 1:
            raise sa.exc.MultipleResultsFound("more than one row where one was expected")
        values = [v if p is None else p(v) for v, p in zip(rows[0], compiled.results, strict=True)]
        return compiled.row(*values)

    def _run(
        self, conn: sa.Connection, params: Mapping[str, Any], compiled: _Compiled | None = None
    ) -> Any:
        compiled = compiled or self._compile(conn.dialect, params)
        values = [params[name] if p is None else p(params[name]) for name, p in compiled.binds]
        dbapi = conn.connection.dbapi_connection
        cursor = dbapi.cursor()
        try:
            cursor.execute(compiled.sql, values)
        except conn.dialect.loaded_dbapi.Error as exc:
            cursor.close()
            raise sa.exc.DBAPIError.instance(
                compiled.sql, values, exc, conn.dialect.loaded_dbapi.Error
            ) from exc
        return cursor

    def _compile(self, dialect: Dialect, params: Mapping[str, Any]) -> _Compiled:
        key = (type(dialect), dialect.paramstyle, frozenset(params))
        compiled = self._compiled.get(key)
        if compiled is None:
            compiled = self._compiled[key] = _compile(self.statement, dialect, list(params))
        return compiled


def _compile(statement: sa.Executable, dialect: Dialect, keys: list[str]) -> _Compiled:
    compiled = statement.compile(dialect=dialect, column_keys=keys)
    binds = tuple(
        (name, compiled.binds[name].type.dialect_impl(dialect).bind_processor(dialect))
        for name in compiled.positiontup or ()
    )
    row = None
    results: tuple[Callable[[Any], Any] | None, ...] = ()
    if isinstance(statement, sa.Select):
        columns = list(statement.selected_columns)
        results = tuple(
            c.type.dialect_impl(dialect).result_processor(dialect, None) for c in columns
        )
        row = NamedTuple("Row", [(c.key, Any) for c in columns])  # type: ignore[misc]
    return _Compiled(compiled.string, binds, results, row)

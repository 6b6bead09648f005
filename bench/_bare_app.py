"""The anchor of the API benchmarks: a bare FastAPI app with one GET and one small POST route,
served by uvicorn exactly as the studio is. Its figures say what the framework itself costs on
this machine at the moment of the run."""

from __future__ import annotations

from fastapi import FastAPI
from pydantic import BaseModel

app = FastAPI()


class Small(BaseModel):
    a: float
    b: list[float]


@app.get("/ping")
def ping() -> dict[str, str]:
    return {"status": "ok"}


@app.post("/echo")
def echo(body: Small) -> dict[str, float]:
    return {"sum": body.a + sum(body.b)}

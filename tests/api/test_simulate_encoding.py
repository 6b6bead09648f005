"""``?encoding=binary`` on a simulation: the same numbers, bit for bit, in a fraction of the
bytes; documented in OpenAPI; CSV unchanged."""

from __future__ import annotations

import base64
import struct

from app.api.encoding import ARRAYS_MEDIA_TYPE, decode_arrays

RUN = {"torques": [0.2, 0.25], "t_end": 5.0, "dt": 0.01}


def test_binary_arrays_are_the_json_numbers_exactly(client):
    plain = client.post("/api/tracked/simulate", json=RUN)
    packed = client.post("/api/tracked/simulate?encoding=binary", json=RUN)
    assert plain.status_code == packed.status_code == 200, packed.text
    assert packed.headers["content-type"] == ARRAYS_MEDIA_TYPE
    a, b = plain.json(), packed.json()
    assert len(a["t"]) == 501
    t = b["t"]
    assert t["dtype"] == "<f8" and t["shape"] == [501]
    raw = base64.b64decode(t["data"])
    # little-endian float64, decoded by hand: the struct module, not the studio's decoder
    assert list(struct.unpack("<501d", raw)) == a["t"]
    assert decode_arrays(b) == a  # every array, and the other fields untouched
    assert isinstance(b["warnings"], list) and b["gamma_source"] == a["gamma_source"]
    assert len(packed.content) < 0.75 * len(plain.content)  # 10.7 characters a number


def test_csv_stays_exact_text(client):
    r = client.post("/api/tracked/simulate?format=csv&encoding=binary", json=RUN)
    assert r.status_code == 200 and r.headers["content-type"].startswith("text/csv")
    header, first = r.text.splitlines()[:2]
    assert header.split(",")[0] == "t" and first.split(",")[0] in ("0", "0.0")


def test_the_encoding_is_documented(client):
    op = client.get("/openapi.json").json()["paths"]["/api/tracked/simulate"]["post"]
    param = next(p for p in op["parameters"] if p["name"] == "encoding")
    assert param["schema"]["enum"] == ["json", "binary"] or "binary" in str(param["schema"])
    assert ARRAYS_MEDIA_TYPE in op["responses"]["200"]["content"]
    assert "base64" in param["description"]


def test_an_unknown_encoding_is_422(client):
    r = client.post("/api/tracked/simulate?encoding=msgpack", json=RUN)
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == ["query", "encoding"]

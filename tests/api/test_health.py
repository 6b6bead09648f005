from app import __version__


def test_health(client):
    r = client.get("/api/health")
    assert r.status_code == 200
    assert r.json() == {"status": "ok", "version": __version__}


def test_openapi_docs(client):
    assert client.get("/docs").status_code == 200
    spec = client.get("/openapi.json").json()
    for path in (
        "/api/tracked/kinematics",
        "/api/tracked/torques",
        "/api/tracked/simulate",
        "/api/motion/evaluate",
    ):
        assert path in spec["paths"]


def test_presets_list_section_8_values(client):
    presets = {p["name"]: p for p in client.get("/api/presets").json()["tracked"]}
    p = presets["paper-section-8"]["params"]
    # Paper section 8, Simulink data.
    assert p["r"] == 0.02794 and p["H"] == 0.12 and p["s1"] == p["s2"] == 0.011
    assert p["m"] == 1.1 and p["m_R"] == 3.04 and p["G"] == 51.404 and p["P_u"] == 10
    assert p["I_R"] == 0.0194 and p["I_Z"] == 0.000651 and p["I_X"] == 0.000059
    assert p["F_w"] == 18.639 and p["F_D"] == p["W_t1"] == p["W_t2"] == p["M_p"] == 0


def test_oversized_body_is_413(client):
    r = client.post(
        "/api/motion/evaluate",
        content=b"x" * (300 * 1024),
        headers={"content-type": "application/json"},
    )
    assert r.status_code == 413


def test_pages_link_the_sweep_page(client):
    landing = client.get("/").text
    assert 'href="/static/sweeps.html"' in landing
    assert client.get("/static/sweeps.html").status_code == 200

"""The docs pages name only this server's assets (no CDN), and those assets are served."""

from __future__ import annotations

import re


def _urls(html: str) -> list[str]:
    return re.findall(r"""(?:src|href)=["']([^"']+)["']""", html) + re.findall(
        r"""url: ?['"]([^'"]+)['"]""", html
    )


def test_docs_and_redoc_load_their_assets_from_the_server(client):
    for page in ("/docs", "/redoc"):
        r = client.get(page)
        assert r.status_code == 200 and "text/html" in r.headers["content-type"]
        urls = _urls(r.text)
        assert urls, page
        for url in urls:
            assert url.startswith("/"), f"{page} loads {url} from elsewhere"
            if url.endswith((".js", ".css")):
                asset = client.get(url)
                assert asset.status_code == 200 and len(asset.content) > 10_000, url

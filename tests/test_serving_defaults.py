"""The documented ways to serve the dashboard are safe by default: bound to 127.0.0.1, the
websocket origin never a wildcard, the container's origin from an environment variable."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
DOCKERFILE = (ROOT / "Dockerfile").read_text()


def test_readme_start_command_binds_localhost():
    serve = [line for line in README.splitlines() if ".venv/bin/panel serve" in line]
    assert serve and all("--address 127.0.0.1" in line for line in serve)
    assert "docker run -p\n127.0.0.1:5006:5006" in README or "docker run -p 127.0.0.1:5006:5006" in README


def test_no_wildcard_websocket_origin():
    for text in (README, DOCKERFILE):
        assert not re.search(r"allow-websocket-origin[= ]\*|BOKEH_ALLOW_WS_ORIGIN=\*", text)
    origin = re.search(r"^ENV BOKEH_ALLOW_WS_ORIGIN=(\S+)", DOCKERFILE, flags=re.M)
    assert origin and set(origin.group(1).split(",")) == {"localhost:5006", "127.0.0.1:5006"}
    assert "--allow-websocket-origin" not in DOCKERFILE.split("CMD", 1)[1]  # the variable decides

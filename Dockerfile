# Rotor modes dashboard: `docker build -t rotormodes . && docker run -p 127.0.0.1:5006:5006 rotormodes`
# then open http://localhost:5006/main
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    OMP_NUM_THREADS=1 \
    OPENBLAS_NUM_THREADS=1

RUN useradd --create-home --uid 1000 app
WORKDIR /home/app/rotormodes

# dependencies first (cached layer), then the code
COPY pyproject.toml README.md ./
COPY engine ./engine
COPY app ./app
RUN pip install ".[app]"

USER app
EXPOSE 5006
# Computations run in worker processes shared by all sessions (app/pool.py, app/scheduler.py):
# single points in one per CPU by default (ROTORMODES_WORKERS=N; 0: in the server's threads
# instead), sweep points in one idle-priority process per CPU (ROTORMODES_BACKGROUND_WORKERS=N).
# ROTORMODES_TIMING=1 logs where a slider step's time goes (queue waits, run times).
# Browsers may only open the page's websocket from these origins (host:port as typed in the
# browser); set your own, e.g. `docker run -e BOKEH_ALLOW_WS_ORIGIN=dashboard.example.org:5006 ...`
ENV BOKEH_ALLOW_WS_ORIGIN=localhost:5006,127.0.0.1:5006

HEALTHCHECK --interval=30s --timeout=5s --start-period=60s --retries=3 \
    CMD python -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:5006/liveness', timeout=4)" || exit 1

# the same start command as the browser tests (which bind 127.0.0.1 and their own port and origin);
# --setup computes the default page in the workers before the server accepts the first visitor
# (inside the container the server listens on all its interfaces so that the published port reaches it;
# which host addresses publish it is `docker run -p`'s choice: 127.0.0.1:5006:5006 for this machine only)
CMD ["panel", "serve", "app/main.py", "--address", "0.0.0.0", "--port", "5006", \
     "--setup", "app/warmup.py", "--liveness", "--num-procs", "1"]

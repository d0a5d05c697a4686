# viscospring: the API and page on port 8000.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    VISCOSPRING_HOST=0.0.0.0 \
    VISCOSPRING_PORT=8000 \
    VISCOSPRING_PREBUILT_NUMBA_CACHE=/opt/viscospring/numba-cache \
    NUMBA_CACHE_DIR=/tmp/numba-cache

WORKDIR /srv/viscospring

# Dependencies first, read from pyproject.toml and pinned by constraints.txt, so code changes do not reinstall them.
COPY pyproject.toml constraints.txt ./
RUN python -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies']))" > /tmp/requirements.txt \
 && pip install -r /tmp/requirements.txt -c constraints.txt

COPY README.md ./
COPY app ./app
# Install the package, then compile every kernel once (the warm-up) into the pre-built cache.
# At start, python -m app copies that cache to NUMBA_CACHE_DIR (a tmpfs under a read-only root), so nothing compiles.
RUN pip install --no-deps . \
 && NUMBA_CACHE_DIR="$VISCOSPRING_PREBUILT_NUMBA_CACHE" python -c "from app.web.warmup import warm_kernels; warm_kernels()" \
 && chmod -R a+rX "$VISCOSPRING_PREBUILT_NUMBA_CACHE" \
 && useradd --uid 10001 --user-group --no-create-home --shell /usr/sbin/nologin viscospring

USER 10001:10001
EXPOSE 8000
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
  CMD ["python", "-c", "import sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:8000/healthz', timeout=4).status != 200)"]
# Exec form: python is PID 1 and gets SIGTERM itself; uvicorn then finishes requests in flight and exits.
STOPSIGNAL SIGTERM
CMD ["python", "-m", "app"]

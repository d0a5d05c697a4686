# viscospring: the API and page on port 8000.
#
#   docker build -t viscospring .
#   docker run --rm -p 8000:8000 --read-only --tmpfs /tmp viscospring
#
# The base is a build argument: any Debian-like image with Python 3.11 or newer and its venv module
# (the default, or a locally made one where no registry is reachable; see docs/serving.md, "Container").
ARG BASE_IMAGE=python:3.11-slim
FROM ${BASE_IMAGE}

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    VIRTUAL_ENV=/opt/venv \
    PATH=/opt/venv/bin:$PATH \
    VISCOSPRING_HOST=0.0.0.0 \
    VISCOSPRING_PORT=8000 \
    VISCOSPRING_PREBUILT_NUMBA_CACHE=/opt/viscospring/numba-cache \
    NUMBA_CACHE_DIR=/tmp/numba-cache

WORKDIR /srv/viscospring

# A virtual environment of its own: the base's Python may be the system's (externally managed).
# Dependencies first, read from pyproject.toml and pinned by constraints.txt, so code changes do not reinstall them.
COPY pyproject.toml constraints.txt ./
RUN python3 -m venv "$VIRTUAL_ENV" \
 && python -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies']))" > /tmp/requirements.txt \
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
HEALTHCHECK --interval=30s --timeout=5s --start-period=60s --retries=3 \
  CMD ["python", "-c", "import os, sys, urllib.request; sys.exit(urllib.request.urlopen('http://127.0.0.1:%s/readyz' % os.environ.get('VISCOSPRING_PORT', '8000'), timeout=4).status != 200)"]
# Exec form: python is PID 1 and gets SIGTERM itself; the service closes its queue, finishes the runs in flight and exits.
STOPSIGNAL SIGTERM
CMD ["python", "-m", "app"]

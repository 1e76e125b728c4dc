# auvfleet on Ray: one image for the Ray head, the Ray workers and the API.
# The Ray and Python versions match the project's (ray 2.60.0, Python 3.11).
FROM rayproject/ray:2.60.0-py311-cpu

# A C++ compiler for the pybind11 extension (core.sim._native).
USER root
RUN apt-get update \
    && apt-get install -y --no-install-recommends build-essential \
    && rm -rf /var/lib/apt/lists/*
USER ray

WORKDIR /home/ray/auvfleet
COPY --chown=ray:users pyproject.toml setup.py README.md alembic.ini ./
COPY --chown=ray:users core ./core
COPY --chown=ray:users workers ./workers
COPY --chown=ray:users services ./services
COPY --chown=ray:users migrations ./migrations
COPY --chown=ray:users examples ./examples

# CPU-only torch first (the pinned version), then the project with its extension built.
RUN pip install --no-cache-dir "torch==2.13.0" --index-url https://download.pytorch.org/whl/cpu \
    && pip install --no-cache-dir . \
    && python -c "import core.sim._native, services.api.app, migrations"

ENV AUVFLEET_HOST=0.0.0.0 \
    AUVFLEET_PORT=8000 \
    AUVFLEET_DB_PATH=/data/auvfleet.db \
    RAY_AUTH_MODE=disabled

USER root
RUN mkdir -p /data && chown ray:users /data
USER ray
VOLUME ["/data"]
EXPOSE 8000
CMD ["auvfleet", "serve"]

# A Ray cluster (head + scalable workers) and the auvfleet API on it.
#   docker compose build
#   docker compose up -d --scale ray-worker=4
#   curl http://localhost:8000/healthz
# The API container joins the cluster as a Ray node with no CPUs (a driver must
# run on a node), so every design search runs on the head or a worker.
x-auvfleet-image: &image
  image: auvfleet:latest
  shm_size: 2gb
  environment:
    RAY_AUTH_MODE: disabled

services:
  ray-head:
    <<: *image
    build: .
    command: ray start --head --port=6379 --dashboard-host=0.0.0.0 --block
    ports:
      - "8265:8265"

  ray-worker:
    <<: *image
    command: ray start --address=ray-head:6379 --block
    depends_on:
      - ray-head
    deploy:
      replicas: 2

  api:
    <<: *image
    command: >-
      sh -c "ray start --address=$${RAY_ADDRESS} --num-cpus=0
      && exec auvfleet serve --host 0.0.0.0 --port 8000"
    environment:
      RAY_AUTH_MODE: disabled
      RAY_ADDRESS: ray-head:6379
      AUVFLEET_DB_PATH: /data/auvfleet.db
      AUVFLEET_HOST: 0.0.0.0
      AUVFLEET_PORT: "8000"
    ports:
      - "8000:8000"
    volumes:
      - auvfleet-data:/data
    depends_on:
      - ray-head
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://127.0.0.1:8000/healthz')"]
      interval: 10s
      timeout: 5s
      retries: 12

volumes:
  auvfleet-data:

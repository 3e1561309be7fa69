# `docker compose -f docker/compose.yaml up --build`, from the project's root or from docker/.
#
# The server binds beyond loopback inside its container and the port is published, so it needs a
# token: export ORO_TOKEN first (e.g. `export ORO_TOKEN=$(openssl rand -hex 32)`); compose
# refuses to start without it. Clients send `Authorization: Bearer $ORO_TOKEN`.
name: oro-shoes

services:
  kb:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: oro-shoes:latest
    ports:
      - "6970:6970"
    environment:
      ORO_TOKEN: ${ORO_TOKEN:?export ORO_TOKEN (e.g. openssl rand -hex 32) before starting}
    volumes:
      - kb-data:/data
    restart: unless-stopped

  # The geometry worker, live: perception frames in over HTTP and websocket on 6971 (POST /frames,
  # WS /frames, POST /tell, GET /health; worker/live.py), each agent's fact changes out into
  # `kb`, with the same token (for `kb`, and for its own endpoints), which `oro worker` reads
  # from ORO_TOKEN: never on its command line, which `ps` shows every user of the host (the
  # environment, like the kb's, only those who may run `docker inspect`).
  # The scene is a scenario file (its story is not replayed); the shipped ones are mounted
  # read-only. Alternatively `oro serve --scenario FILE` runs the worker inside the server
  # (under /geometry).
  geometry:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: oro-shoes:latest
    command:
      - oro
      - worker
      - --kb
      - http://kb:6970
      - --scene
      - /scenarios/paper-fig1.yaml
      - --listen
      - 0.0.0.0:6971
    ports:
      - "6971:6971"
    environment:
      ORO_TOKEN: ${ORO_TOKEN:?export ORO_TOKEN before starting}
    volumes:
      - ../geometry/scenario/shipped:/scenarios:ro
    depends_on:
      kb:
        condition: service_healthy
    # the image's check probes the server's port; this one the worker's
    healthcheck:
      test: ["CMD", "python", "-c", "import os, urllib.request as u; t = os.environ.get('ORO_TOKEN'); u.urlopen(u.Request('http://127.0.0.1:6971/health', headers={'Authorization': 'Bearer ' + t} if t else {}), timeout=4)"]
      interval: 30s
      timeout: 5s
      start_period: 30s
      retries: 3
    restart: unless-stopped

volumes:
  kb-data:

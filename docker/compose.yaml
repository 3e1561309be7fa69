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

  # The geometry worker (perception -> geometry -> beliefs) comes with a later issue. It talks
  # to `kb` over HTTP and the events websocket, with the same token:
  #
  # geometry:
  #   build:
  #     context: ..
  #     dockerfile: docker/Dockerfile
  #   command: ["oro", "geometry", "--server", "http://kb:6970"]
  #   environment:
  #     ORO_TOKEN: ${ORO_TOKEN:?export ORO_TOKEN before starting}
  #   depends_on:
  #     kb:
  #       condition: service_healthy
  #   restart: unless-stopped

volumes:
  kb-data:

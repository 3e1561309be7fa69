# The knowledge server's image: `oro serve` on 0.0.0.0:6970, its durable store in /data.
#
# Build and run from the project's root (the build context is the root):
#
#   docker build -f docker/Dockerfile -t oro-shoes .
#   docker run -p 6970:6970 -v oro-data:/data -e ORO_TOKEN="$(openssl rand -hex 32)" oro-shoes
#
# or `docker compose -f docker/compose.yaml up`. Every `oro serve` flag has an ORO_* variable
# (api/settings.py): ORO_PORT, ORO_ROBOT_ID, ORO_QUERY_TIMEOUT_S, ...
#
# ORO_TOKEN: the server binds beyond loopback here, so anyone who can reach the port can read
# and change every model unless a token is set. Pass ORO_TOKEN at run time (never bake it into
# the image); clients then send `Authorization: Bearer <token>`. Without it the server prints a
# warning at start-up and serves everyone.
#
# The ORO / KnowledgeCore socket (pykb, pyoro, liboro; docs/oro-socket.md) is OFF in the image
# (ORO_ORO_PORT=0): it has no authentication and cannot check ORO_TOKEN, and bound to the
# container's loopback it would be unreachable anyway. ORO_ORO_HOST=0.0.0.0 is set so that
# turning it on takes two explicit variables, one of which says it is insecure:
#
#   docker run ... -e ORO_ORO_PORT=6969 -e ORO_ORO_INSECURE=true -p 127.0.0.1:6969:6969 oro-shoes
#
# Whoever reaches that port can then read and change every model, token or not: publish it on
# the host's loopback (as above), or on a network only the robot is on. ORO_ORO_PORT without
# ORO_ORO_INSECURE is refused at start-up (exit 2, saying why). Compose: compose.oro-insecure.yaml.
#
# The base image is pinned: its full version tag, and the digest of that tag's multi-platform
# index (the digest decides; the tag says what it is). Change both together.
FROM python:3.11.14-slim-bookworm@sha256:65a93d69fa75478d554f4ad27c85c1e69fa184956261b4301ebaf6dbb0a3543d

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

# A non-root user owns the data volume; the directory is made (and chowned) before VOLUME so
# a fresh named volume starts out owned by it.
RUN useradd --system --create-home --uid 10001 --user-group oro \
    && mkdir /data \
    && chown oro:oro /data

WORKDIR /src
COPY pyproject.toml setup.py README.md constraints.txt ./
COPY contracts ./contracts
COPY serving ./serving
COPY oro_server ./oro_server
COPY api ./api
COPY geometry ./geometry
COPY worker ./worker
COPY clients ./clients
COPY demo ./demo
COPY ontologies ./ontologies
# a regular (not editable) install from the lock (constraints.txt, the versions the tests
# passed with): the sources are not needed afterwards. The geometry worker's sight-ray kernels
# (geometry/sight/_kernels.c) are compiled here: a C compiler is installed for the build and
# removed after it.
RUN apt-get update \
    && apt-get install -y --no-install-recommends gcc libc6-dev \
    && pip install --no-cache-dir -c constraints.txt . \
    && apt-get purge -y --auto-remove gcc libc6-dev \
    && rm -rf /var/lib/apt/lists/* /src
WORKDIR /home/oro

VOLUME /data
USER oro

ENV ORO_HOST=0.0.0.0 \
    ORO_DATA_DIR=/data \
    ORO_ORO_PORT=0 \
    ORO_ORO_HOST=0.0.0.0

EXPOSE 6970

# No curl in the slim image: python's urllib, with the token when one is set. A non-2xx answer
# or no answer raises, so the exit status is non-zero.
HEALTHCHECK --interval=30s --timeout=5s --start-period=30s --retries=3 \
    CMD ["python", "-c", "import os, urllib.request as u; t = os.environ.get('ORO_TOKEN'); u.urlopen(u.Request('http://127.0.0.1:' + os.environ.get('ORO_PORT', '6970') + '/health', headers={'Authorization': 'Bearer ' + t} if t else {}), timeout=4)"]

CMD ["oro", "serve"]

# INSECURE, opt-in: the ORO / KnowledgeCore socket (pykb, pyoro, liboro; docs/oro-socket.md) of
# the `kb` service, published on the host's loopback only, 127.0.0.1:6969:
#
#   docker compose -f docker/compose.yaml -f docker/compose.oro-insecure.yaml up --build
#
# The protocol has no authentication and cannot check ORO_TOKEN: any process that can reach
# the published port reads and changes every model, token or not (REST still requires the
# token). Keep the host side on 127.0.0.1, or on an address only the robot's network reaches;
# never on 0.0.0.0 of a shared machine. Inside the container the socket binds 0.0.0.0 (the
# image's ORO_ORO_HOST), which the server refuses without ORO_ORO_INSECURE.
services:
  kb:
    environment:
      ORO_ORO_PORT: "6969"
      ORO_ORO_INSECURE: "true"
    ports:
      - "127.0.0.1:6969:6969"

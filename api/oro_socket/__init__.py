"""The ORO / KnowledgeCore socket protocol (TCP, line framed, ``#end#``-terminated), beside REST.

What pykb, pyoro and liboro speak: ``oro serve`` listens for it on ``--oro-port`` (6969 unless
told otherwise; 0 turns it off), on the same knowledge base, models and events as REST.

- :mod:`~api.oro_socket.framing`: bytes to requests, replies to bytes (sans I/O);
- :mod:`~api.oro_socket.arguments`: a request's arguments bound to a method's signature, typed;
- :mod:`~api.oro_socket.methods`: the method table, one typed handler per wire name;
- :mod:`~api.oro_socket.results`: terms and rows as KnowledgeCore's clients read them;
- :mod:`~api.oro_socket.targets`: the models a call names;
- :mod:`~api.oro_socket.events`: ``subscribe`` and its events on the subscribing connection;
- :mod:`~api.oro_socket.session`: the shared services and one connection's state;
- :mod:`~api.oro_socket.dispatch`: one frame in, its reply out;
- :mod:`~api.oro_socket.connection`: one connection, an asyncio protocol answering as bytes come;
- :mod:`~api.oro_socket.server`: the asyncio server, its limits and its security rules.

``docs/oro-socket.md`` says what is served, with which flags and limits.
"""

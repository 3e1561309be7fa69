"""The knowledge core: one RDF model per agent, incremental OWL-RL inference, events, history,
durable storage. No HTTP in here: ``api`` serves it."""

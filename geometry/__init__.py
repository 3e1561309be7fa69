"""The geometry worker: scene, visibility with occlusion, spatial facts from each agent's
perspective, and the belief algorithm (the paper's Algorithm 2). Pushes only fact changes into
the agents' models."""

"""What an agent sees: rays from its eyes, cast through layers of meshes, occlusion, gaze."""

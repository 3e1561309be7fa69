"""The scene and its input: shapes as meshes, world boxes, perception frames."""

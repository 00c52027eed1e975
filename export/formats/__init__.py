"""The package's file formats: each encoder returns bytes; writers put them on disk."""

#: What ``geargen assemble`` writes, by extension: one pose (GLB, STL, 3MF) or a cycle (GIF).
#: Here, not beside the writers: the command line's parser names them without loading them.
ASSEMBLY_FORMATS = (".glb", ".stl", ".3mf", ".gif")

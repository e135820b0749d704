# tests for textures/ (owned by the textures work)

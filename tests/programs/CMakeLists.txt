# tests for programs/ (owned by the programs work)

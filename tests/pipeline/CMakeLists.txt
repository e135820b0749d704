# tests for pipeline/ (owned by the pipeline work)

"""Workflow support: the config and its schema, each stage's config slice and paths, job
resources and the makespan replay."""

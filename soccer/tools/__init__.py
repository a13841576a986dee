"""The commands: cli, matches, scenarios, experiments, the coefficient fit, trajectory logs, benchmarks."""

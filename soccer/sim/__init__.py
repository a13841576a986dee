"""The server side, with ground truth: configuration, scene, world, perception, referee and the
cycle engine (`Game`)."""

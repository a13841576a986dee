"""The MJCF models: pitch.xml, player.xml, ball.xml. Installed as the package `soccer.models` (see
pyproject.toml), so that an installed copy carries them; soccer/sim/scene.py assembles them."""

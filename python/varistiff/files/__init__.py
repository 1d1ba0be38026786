"""File formats: joint and robot files (TOML), the TOML reader with line numbers in errors,
and strict JSON text. The formats (``joint_toml``, ``robot_toml``) sit below the models they
build, the loaders (``joint_file``, ``robot_file``) above them."""

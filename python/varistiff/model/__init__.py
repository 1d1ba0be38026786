"""The models: elastic elements, joints, rigid bodies, presets, the controller design, the
collision observer's settings, scenarios (references, disturbances, plant options) and the
typed configuration they hand the core. Nothing here runs a simulation."""

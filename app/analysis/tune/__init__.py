"""The frame-budget tuner (``noisefx tune``): measure each effect's quality knobs on this
renderer for this scene (:mod:`.tables`), keep each effect's Pareto front and choose one point
per effect by a multiple-choice knapsack under the budget (:mod:`.choose`), then write the
scene with the chosen values (:mod:`.run`)."""

"""The schema library: value kinds, fields and rules, validation and reference generation.

It knows nothing of passes or scenes; the scene layer and every effect declare their settings
with it (:func:`noisefx.schema.fields.setting`)."""

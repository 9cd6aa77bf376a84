// Placeholder: filled in by its owner; see the brief.

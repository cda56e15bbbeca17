# pre-commit hook definitions of graphrt (https://pre-commit.com); see docs/ci.md.
- id: graphrt-validate
  name: graphrt validate
  description: Check graphrt graph documents (YAML/JSON) and the rig and clip files they name.
  entry: graphrt validate
  language: python
  # Graph documents under graphs/; override `files:` in your .pre-commit-config.yaml
  # to point at another folder (docs/ci.md, "Scoping the hook").
  files: ^graphs/.*\.(ya?ml|json)$
  pass_filenames: true
  require_serial: false

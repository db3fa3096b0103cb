site_name: gloam
site_description: Real-time rendering of the classic lighting techniques, headless on OpenGL
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Getting started: index.md
  - User guide:
      - Shadows: guide/shadows.md
      - Fog: guide/fog.md
      - Environment maps: guide/environment-maps.md
      - Normal maps: guide/normal-maps.md
      - Scene format: scene-format.md
      - Conventions: conventions.md
      - Batch rendering: batch.md
      - Choosing the GPU: devices.md
  - Lecture companion:
      - generated/lecture/index.md
      - generated/lecture/cubemap-indexing.md
      - generated/lecture/cubemap-layout.md
      - generated/lecture/sphere-mapping.md
      - generated/lecture/capturing.md
      - generated/lecture/normal-mapping.md
      - generated/lecture/projective-shadows.md
      - generated/lecture/shadow-buffer.md
      - generated/lecture/soft-shadows.md
      - generated/lecture/raytraced-shadows.md
      - generated/lecture/fog.md
      - generated/lecture/planar-vs-radial.md
  - Gallery: generated/gallery.md
  - Reference:
      - Scene file: generated/scene-reference.md
      - Command line: generated/cli.md
      - Python API: api.md
  - Architecture: architecture.md
hooks:
  - docs/hooks/gloam_docs.py
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            heading_level: 2
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
exclude_docs: |
  hooks/

# The documentation site: `pip install -e ".[docs]" && mkdocs build --strict` (into build/site/).
site_name: ibfsi
site_description: Immersed-boundary / finite-element fluid-structure interaction of soft swimmers (Python + Taichi)
docs_dir: docs
site_dir: build/site          # build/ is git-ignored
strict: false                 # CI and the README pass --strict

exclude_docs: |
  /_hooks/

hooks:
  - docs/_hooks/schema.py     # reference/schema.md: the output of `ibfsi schema`

validation:
  nav:
    omitted_files: warn       # a page missing from the nav fails --strict
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - search.highlight
    - content.code.copy

markdown_extensions:
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: null
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 3
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            show_signature_annotations: true
            separate_signature: true

nav:
  - Home: index.md
  - Getting started: getting_started.md
  - Guide:
      - Running cases: guide/running.md
      - Case files: guide/case_files.md
      - Python API: guide/python_api.md
      - Sweeps and convergence studies: guide/sweeps.md
      - Reproducing the paper: guide/reproducing_the_paper.md
  - Studies:
      - Wave speeds (Table 1): studies/wave_speed.md
      - Ring resonance: studies/ring_resonance.md
      - Swimming (issue 21): studies/swimming.md
      - Turning: studies/turning.md
      - The previous stroke: studies/previous_stroke.md
      - The swim factor study:
          - Overview: swim_factors/README.md
          - Criteria: swim_factors/criteria.md
          - Factor table: swim_factors/factors.md
          - The text-read pulse: swim_factors/pulse_text.md
          - The rounded rim: swim_factors/rim.md
          - The 2D section: swim_factors/section_2d/factors.md
      - Nodes one cell apart:
          - Overview: solid_spacing/README.md
          - Criteria: solid_spacing/criteria.md
          - Results: solid_spacing/results.md
      - Viscoelastic mesoglea:
          - Overview: viscoelastic/README.md
          - Criteria: viscoelastic/criteria.md
          - Table: viscoelastic/viscoelastic.md
      - The axisymmetric mode:
          - Status: axisymmetric/README.md
          - Report: axisymmetric/report.md
          - Criteria: axisymmetric/criteria.md
          - Swim convergence: axisymmetric/swim_converge_axisymmetric.md
          - The wall and the period: axisymmetric/swim_wall_axisymmetric.md
          - The box at r/64: axisymmetric/swim_box_axisymmetric.md
          - Nodes half a cell apart: axisymmetric/swim_density_axisymmetric.md
          - Nodes h/4 (r/64, r/128) and r/256 at h/2: axisymmetric/swim_spacing_axisymmetric.md
          - Nodes h/8 at r/128: axisymmetric/swim_spacing_axisymmetric_h8.md
          - r/256 with the nodes h/4: axisymmetric/swim_spacing_axisymmetric_r256_h4.md
          - Three cycles at the finer node spacings: axisymmetric/swim_cycles_axisymmetric.md
          - Ten cycles: axisymmetric/swim_periodic_axisymmetric.md
          - Ten cycles at r/16, nodes one cell apart: axisymmetric/swim_periodic_axisymmetric_h1.md
          - Ten cycles at r/64, three node spacings: axisymmetric/swim_spacing_periodic_axisymmetric.md
          - Ten cycles at r/64, the two larger boxes: axisymmetric/swim_box_periodic_axisymmetric.md
          - Ten cycles with the nodes h/8 (r/64, r/32): axisymmetric/swim_spacing_periodic_axisymmetric_h8.md
          - Ten cycles at r/96 and r/48: axisymmetric/swim_grid_periodic_axisymmetric.md
          - Ten cycles at r/64 with dt/2: axisymmetric/swim_dt_periodic_axisymmetric.md
          - Twenty cycles at r/48, r/64 (dt, dt/2) and r/96: axisymmetric/swim_long_periodic_axisymmetric.md
          - Forty cycles at r/48 and r/64: axisymmetric/swim_forty_axisymmetric.md
          - The first cycle over the placements: axisymmetric/swim_placement_axisymmetric_stats.md
          - The placement sweep (addendum 11): axisymmetric/swim_placement_axisymmetric.md
          - A shift and a shorter dt at r/64: axisymmetric/swim_sensitivity_axisymmetric.md
          - One per cent changes at r/64: axisymmetric/swim_conditioning_axisymmetric.md
          - One per cent of tension at r/128: axisymmetric/swim_conditioning_axisymmetric_r128.md
          - One per cent of tension at r/64, raised half a cell: axisymmetric/swim_conditioning_axisymmetric_shifted.md
          - The placement sweep with the nodes h/4: axisymmetric/swim_placement_axisymmetric_h4.md
          - The first cycle's stroke and drift: axisymmetric/swim_drift_axisymmetric.md
          - The direction map at r/32: axisymmetric/direction_map_axisymmetric_r32_map.md
          - The direction map at r/64: axisymmetric/direction_map_axisymmetric_r64_map.md
          - The direction map at r/64, nodes h/4: axisymmetric/direction_map_axisymmetric_r64_h4_map.md
          - The 3D wave speed on three grids: axisymmetric/wave_speed_grids_3d.md
          - Squeeze and release: axisymmetric/squeeze_release.md
          - The Hoover & Miller bell: axisymmetric/hoover_miller_shape.md
          - The Hoover & Miller bell's swim: axisymmetric/swim_hoover_miller_axisymmetric.md
      - Reports and tables:
          - Wave speeds: figures/wave_speed/report.md
          - Ring resonance 2D: figures/ring_resonance_2d/report.md
          - Turning 3D, text pulse: figures/turning_3d_text/report.md
          - Turning 3D, earlier pulse, one-cell mesh: figures/turning_3d_1cell/report.md
          - Turning 3D, one-cell mesh, 100 Pa table: figures/turning_3d_1cell/table_mu_ref.md
          - Turning 3D, one-cell mesh, 25 Pa table: figures/turning_3d_1cell/table_mu_soft.md
          - Turning 3D, one-cell mesh, 400 Pa table: figures/turning_3d_1cell/table_mu_stiff.md
          - Turning 3D, earlier pulse, half-cell mesh: figures/turning_3d_pulse/report.md
          - Turning 3D, half-cell mesh, 100 Pa table: figures/turning_3d_pulse/table_mu_ref.md
          - Turning 3D, half-cell mesh, 25 Pa table: figures/turning_3d_pulse/table_mu_soft.md
          - Turning 3D, previous stroke: figures/turning_3d/report.md
          - Convergence 3D, turn table: figures/convergence_3d/turn_table.md
          - Convergence 3D, grid: figures/convergence_3d/convergence_tau0.2.md
          - Convergence 3D, dt: figures/convergence_3d/convergence_dt_tau0.2.md
          - Convergence 2D section: figures/convergence_3d/convergence_bell_turn_2d.md
          - bell_swim_3d, three cycles: figures/bell_swim_3d_1cell/three_cycles.md
          - Archive (f9cb2e4): figures/archive_f9cb2e4/README.md
          - Archive, turning 2D: figures/archive_f9cb2e4/turning_2d/report.md
          - Archive, multi-cycle 2D: figures/archive_f9cb2e4/multi_cycle_2d/report.md
  - Validation:
      - What the tests check: validation.md
      - Structures: structures/overview.md
      - Structures report: structures/README.md
      - Marker spacing criteria: structures/marker_criteria.md
      - Actuators and driven robots: structures/actuation.md
      - Actuation run criteria: structures/actuation_criteria.md
      - The rigid core (free robots): structures/free_core.md
      - Robots that swim: structures/swim.md
      - Swim run criteria: structures/swim_criteria.md
      - DE jellyfish, model design: structures/de_jelly_model.md
      - Robot sweeps:
          - DEA fish, voltage: structures/robots/de_fish_clamped_voltage/de_fish_clamped_voltage_table.md
          - DEA fish, frequency: structures/robots/de_fish_clamped_frequency/de_fish_clamped_frequency_table.md
          - DEA fish, thrust over ten periods: structures/robots/de_fish_clamped_thrust/de_fish_clamped_thrust_table.md
          - Piezo drive system, frequency: structures/robots/piezo_drive_water_frequency/piezo_drive_water_frequency_table.md
          - Piezo drive system, second grid: structures/robots/piezo_drive_water_frequency_fine/piezo_drive_water_frequency_fine_table.md
          - DEA fish swimming, sphere head (first model): structures/robots/de_fish_swim_frequency_sphere/de_fish_swim_frequency_sphere_table.md
          - DEA fish swimming, sphere head at 3 Hz on the corrected coupling: structures/robots/de_fish_swim_sphere_3hz/de_fish_swim_sphere_3hz_table.md
          - DEA fish swimming (plate head): structures/robots/de_fish_swim_frequency/de_fish_swim_frequency_table.md
          - DEA fish swimming, second grid: structures/robots/de_fish_swim_fine/de_fish_swim_fine_table.md
          - DEA fish swimming, second grid at the peak: structures/robots/de_fish_swim_fine_peak/de_fish_swim_fine_peak_table.md
          - DEA fish swimming, 0.75 Hz to 40 s: structures/robots/de_fish_swim_long/de_fish_swim_long_table.md
          - DEA fish swimming, pitch held: structures/robots/de_fish_swim_pitch_held/de_fish_swim_pitch_held_table.md
          - DEA fish, tethered and free: structures/robots/de_fish_free/de_fish_free_table.md
          - Piezo jellyfish swimming: structures/robots/piezo_jelly_swim/piezo_jelly_swim_table.md
          - DE jellyfish swimming: structures/robots/de_jelly_swim_frequency/de_jelly_swim_frequency_table.md
          - DE jellyfish swimming, wider box: structures/robots/de_jelly_swim_wide/de_jelly_swim_wide_table.md
      - Reliability: reliability.md
      - Performance: performance.md
  - Reference:
      - Case-file reference: reference/schema.md
      - API reference: reference/api.md
      - Code layout: reference/layout.md

$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the msk reproduction workflow (defaults filled in by the schema).
type: object
properties:
  results:
    type: string
    default: results
    description: folder of tables and the report (committed after a full default run)
  figures:
    type: string
    default: paper_figures
    description: folder of figures (committed after a full default run)
  work:
    type: string
    default: work
    description: folder of intermediate results (meshes, kernels); not committed
  gallery:
    type: array
    items: {type: string}
    minItems: 1
    description: data set names drawn in the gallery of meshes
  render:
    type: object
    properties:
      size: {type: integer, minimum: 64, maximum: 4000, default: 400}
    default: {}
  solver:
    type: string
    default: auto
    description: solver for every kernel of the workflow (see msk.qp.SOLVERS)
  centres:
    type: object
    additionalProperties: {type: integer, minimum: 0}
    description: the kernel centre y (vertex index) used for each mesh
  figure1:
    type: object
    properties:
      mesh: {type: string}
      y: {type: integer, minimum: 0}
      scales: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
    required: [mesh, y, scales]
  figure2:
    type: object
    properties:
      n: {type: integer, minimum: 101}
      t: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
    required: [n, t]
  figure4:
    type: object
    properties:
      meshes: {type: array, items: {type: string}, minItems: 1}
      scales: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
    required: [meshes, scales]
  limits:
    type: object
    properties:
      meshes: {type: array, items: {type: string}, minItems: 1}
      scales: {type: array, items: {type: number, minimum: 1}, minItems: 1}
      solver: {type: string}
    required: [meshes, scales, solver]
  solver_agreement:
    type: object
    properties:
      mesh: {type: string}
      scales: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1}
      solvers: {type: array, items: {type: string}, minItems: 1}
    required: [mesh, scales, solvers]
  support_growth:
    type: object
    properties:
      mesh: {type: string}
      smallest: {type: number, exclusiveMinimum: 0}
      largest: {type: number, exclusiveMinimum: 0, maximum: 1}
      steps: {type: integer, minimum: 2}
      eps: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.01}
    required: [mesh, smallest, largest, steps]
  # --- robustness (rules/robustness.smk) ---
  # --- applications (rules/applications.smk) ---
  # --- timing (rules/timing.smk) ---
required: [gallery, centres, figure1, figure2, figure4, limits, solver_agreement, support_growth]
additionalProperties: false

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
required: [gallery]
additionalProperties: false

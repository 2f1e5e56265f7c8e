"""Element families: one module per family (schema, packing, compiled kernel); see base.py.

The model schema builds its element union from the registry, and the family modules use the
schema's base types: importing the schema first, here, lets any family module be imported first.
"""

import judder.model.schema  # noqa: F401

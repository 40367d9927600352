# (placeholder: rules of this area land here)

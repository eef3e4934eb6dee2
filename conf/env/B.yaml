# built-in environment B (docs/maps.md, "Built-in environments A, B, C")
name: B
path: null
# env.division=auto searches for the division (the schema's default: manual)

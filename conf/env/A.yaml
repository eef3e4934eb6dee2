# built-in environment A (docs/maps.md, "Built-in environments A, B, C")
name: A
path: null
# env.division=auto searches for the division (the schema's default: manual)

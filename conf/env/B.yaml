# built-in environment B (README, Maps)
name: B
path: null
# env.division=auto searches for the division (the schema's default: manual)

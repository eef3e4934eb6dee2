# built-in environment A (README, Maps)
name: A
path: null
# env.division=auto searches for the division (the schema's default: manual)

"""What every layer may use while it runs, below the model and everything else:
``outputs`` (how any command writes into a user's folder without harming it)."""

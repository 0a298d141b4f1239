"""Reference data of the crane model and the script that generates it."""

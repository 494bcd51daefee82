"""redundo: statically stable legged locomotion with heavy, redundant legs."""
__version__ = "0.1.0"

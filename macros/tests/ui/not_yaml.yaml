This file holds no robot, only a sentence; YAML reads it as one plain string.

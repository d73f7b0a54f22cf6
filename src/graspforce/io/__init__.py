"""Files in and out: grasp files (YAML/JSON) and what a grasp argument names, bounded text
loading, atomic writes, self-contained HTML pages."""

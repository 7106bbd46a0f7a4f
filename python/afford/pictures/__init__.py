"""Pictures: ``figures`` (matplotlib, headless, the house style), ``topdown`` (worlds and paths
seen from above) and ``viewer`` (3-D views of a world, a scan, a trial or a navigation run), with
``meshes`` (the solids it draws) and ``html`` (a view as one offline HTML file). The reports
(``afford.report``) draw with them."""

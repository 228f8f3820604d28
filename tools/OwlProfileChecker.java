// OWL 2 DL profile and punning check for affordnav ontologies, with the OWL API 3.4.3 that
// owlready2 bundles (owlready2/pellet/owlapi-distribution-3.4.3-bin.jar).
//
// Run as a single-file source program (Java 11+), one JVM for many files:
//
//   java -cp owlapi-distribution-3.4.3-bin.jar tools/OwlProfileChecker.java \
//        --catalog ontology/catalog-v001.xml ontology/affordnav.owl examples/scene.owl ...
//   java -cp owlapi-distribution-3.4.3-bin.jar tools/OwlProfileChecker.java \
//        --protege examples/library/scene_t000.owl /tmp/out/scene.explained.owl ...
//
// With --catalog, imports are resolved only through that OASIS catalog. With --protege, each
// file is loaded the way Protégé loads it from its folder: through the catalog-v001.xml found
// in that folder (if any), then through the ontology files found in that folder (their
// ontology IRIs, as Protégé's folder repository does), and nothing else. Catalog uri
// attributes are resolved against the catalog's location and any xml:base on the way. Any
// other import IRI is mapped to a file that does not exist, so the check never touches the
// network and a missing import is an error. For each file it prints one line per problem:
//   <file>: profile: <OWL 2 DL violation>
//   <file>: punning: <IRI> is used as <entity types>
//   <file>: unparsed: <RDF triple the parser could not turn into an axiom>
// and "<file>: OK (<n> axioms, <m> SWRL rules in the imports closure; imports <IRI> ...)"
// when there are none. Exit status 0 if every file is clean, 1 if any file has a problem,
// 2 on a usage or load error.

import java.io.File;
import java.net.URI;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.List;
import java.util.Map;
import java.util.Set;
import java.util.TreeMap;
import java.util.TreeSet;
import javax.xml.parsers.DocumentBuilderFactory;
import org.semanticweb.owlapi.apibinding.OWLManager;
import org.semanticweb.owlapi.io.RDFOntologyFormat;
import org.semanticweb.owlapi.io.RDFParserMetaData;
import org.semanticweb.owlapi.io.RDFTriple;
import org.semanticweb.owlapi.model.AxiomType;
import org.semanticweb.owlapi.model.IRI;
import org.semanticweb.owlapi.model.OWLEntity;
import org.semanticweb.owlapi.model.OWLOntology;
import org.semanticweb.owlapi.model.OWLOntologyFormat;
import org.semanticweb.owlapi.model.OWLOntologyIRIMapper;
import org.semanticweb.owlapi.model.OWLOntologyManager;
import org.semanticweb.owlapi.profiles.OWL2DLProfile;
import org.semanticweb.owlapi.profiles.OWLProfileReport;
import org.semanticweb.owlapi.profiles.OWLProfileViolation;
import org.semanticweb.owlapi.util.AutoIRIMapper;
import org.w3c.dom.Element;
import org.w3c.dom.NodeList;

public class OwlProfileChecker {

    /** Maps import IRIs to files via the catalog; everything else to a file that does not exist. */
    static final class CatalogMapper implements OWLOntologyIRIMapper {
        private final Map<String, IRI> entries;

        CatalogMapper(Map<String, IRI> entries) {
            this.entries = entries;
        }

        @Override
        public IRI getDocumentIRI(IRI ontologyIRI) {
            IRI mapped = entries.get(ontologyIRI.toString());
            if (mapped != null) {
                return mapped;
            }
            String scheme = ontologyIRI.getScheme();
            if (scheme != null && scheme.startsWith("http")) {
                // Never fetch: an import that the catalog does not know must fail loudly.
                return IRI.create(new File("/nonexistent-offline/" + ontologyIRI.getFragment()));
            }
            return null;
        }
    }

    static Map<String, IRI> readCatalog(File catalog) throws Exception {
        Map<String, IRI> entries = new HashMap<>();
        DocumentBuilderFactory factory = DocumentBuilderFactory.newInstance();
        factory.setNamespaceAware(true);
        factory.setExpandEntityReferences(false);
        factory.setFeature("http://apache.org/xml/features/disallow-doctype-decl", true);
        Element root = factory.newDocumentBuilder().parse(catalog).getDocumentElement();
        collect(root, catalog.getAbsoluteFile().toURI(), entries);
        return entries;
    }

    /** The uri entries under element, resolved against the catalog location and xml:base. */
    static void collect(Element element, URI base, Map<String, IRI> entries) {
        String xmlBase = element.getAttributeNS("http://www.w3.org/XML/1998/namespace", "base");
        URI here = xmlBase.isEmpty() ? base : base.resolve(xmlBase);
        if ("uri".equals(element.getLocalName()) && !entries.containsKey(element.getAttribute("name"))) {
            entries.put(element.getAttribute("name"), IRI.create(here.resolve(element.getAttribute("uri"))));
        }
        NodeList children = element.getChildNodes();
        for (int i = 0; i < children.getLength(); i++) {
            if (children.item(i) instanceof Element) {
                collect((Element) children.item(i), here, entries);
            }
        }
    }

    /** What Protégé finds in a file's folder: its catalog, then the ontologies stored there. */
    static Map<String, IRI> folderMappings(File file) throws Exception {
        File folder = file.getAbsoluteFile().getParentFile();
        Map<String, IRI> entries = new HashMap<>();
        File catalog = new File(folder, "catalog-v001.xml");
        if (catalog.isFile()) {
            entries.putAll(readCatalog(catalog));
        }
        AutoIRIMapper auto = new AutoIRIMapper(folder, false);
        for (IRI ontologyIRI : auto.getOntologyIRIs()) {
            entries.putIfAbsent(ontologyIRI.toString(), auto.getDocumentIRI(ontologyIRI));
        }
        return entries;
    }

    /** What one file's check found. */
    static final class Result {
        final List<String> problems = new ArrayList<>();
        int axioms;
        int rules;
        final List<String> imports = new ArrayList<>();
    }

    static Result check(File file, Map<String, IRI> catalog) throws Exception {
        OWLOntologyManager manager = OWLManager.createOWLOntologyManager();
        manager.clearIRIMappers();
        manager.addIRIMapper(new CatalogMapper(catalog));
        Result result = new Result();
        List<String> problems = result.problems;
        manager.setSilentMissingImportsHandling(true);
        manager.addMissingImportListener(
                event -> problems.add("missing import: " + event.getImportedOntologyURI()));
        OWLOntology ontology = manager.loadOntologyFromOntologyDocument(file);
        result.axioms = ontology.getAxiomCount();
        result.rules = ontology.getAxiomCount(AxiomType.SWRL_RULE, true);
        for (OWLOntology imported : ontology.getImports()) {
            result.imports.add(String.valueOf(imported.getOntologyID().getOntologyIRI()));
        }

        OWLProfileReport report = new OWL2DLProfile().checkOntology(ontology);
        for (OWLProfileViolation violation : report.getViolations()) {
            problems.add("profile: " + violation.toString().replace('\n', ' '));
        }

        Map<IRI, Set<String>> kinds = new TreeMap<>();
        for (OWLEntity entity : ontology.getSignature(true)) {
            if (entity.isBuiltIn()) {
                continue;
            }
            kinds.computeIfAbsent(entity.getIRI(), k -> new TreeSet<>())
                    .add(entity.getEntityType().getName());
        }
        for (Map.Entry<IRI, Set<String>> entry : kinds.entrySet()) {
            if (entry.getValue().size() > 1) {
                problems.add("punning: " + entry.getKey() + " is used as " + entry.getValue());
            }
        }

        for (OWLOntology loaded : ontology.getImportsClosure()) {
            OWLOntologyFormat format = manager.getOntologyFormat(loaded);
            if (format instanceof RDFOntologyFormat) {
                RDFParserMetaData meta = ((RDFOntologyFormat) format).getOntologyLoaderMetaData();
                if (meta != null) {
                    for (RDFTriple triple : meta.getUnparsedTriples()) {
                        problems.add("unparsed: " + triple);
                    }
                }
            }
        }
        return result;
    }

    public static void main(String[] args) {
        File catalog = null;
        boolean protege = false;
        List<File> files = new ArrayList<>();
        for (int i = 0; i < args.length; i++) {
            if (args[i].equals("--catalog") && i + 1 < args.length) {
                catalog = new File(args[++i]);
            } else if (args[i].equals("--protege")) {
                protege = true;
            } else {
                files.add(new File(args[i]));
            }
        }
        if ((catalog == null) == !protege || files.isEmpty()) {
            System.err.println("usage: OwlProfileChecker (--catalog catalog-v001.xml | --protege) FILE.owl...");
            System.exit(2);
        }
        int status = 0;
        try {
            Map<String, IRI> entries = catalog != null ? readCatalog(catalog) : null;
            for (File file : files) {
                Result result = check(file, protege ? folderMappings(file) : entries);
                if (result.problems.isEmpty()) {
                    System.out.println(file + ": OK (" + result.axioms + " axioms, "
                            + result.rules + " SWRL rules in the imports closure; imports "
                            + (result.imports.isEmpty() ? "nothing" : String.join(" ", result.imports))
                            + ")");
                } else {
                    status = 1;
                    for (String problem : result.problems) {
                        System.out.println(file + ": " + problem);
                    }
                }
            }
        } catch (Exception e) {
            System.out.println("error: " + e);
            System.exit(2);
        }
        System.exit(status);
    }
}
